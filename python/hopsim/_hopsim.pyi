"""Type stubs of the compiled module ``hopsim._hopsim`` (the PyO3 binding of the library)."""

from typing import Any

class SceneError(ValueError):
    """An invalid scene, sweep or study: the message names the file (with line and column for a
    parse error) or the field, its value and the allowed range, as the CLI does."""

    fields: list[str] | None
    """Full paths of the fields that break the rule (an out-of-range value, a bad override)."""
    value: str | None
    """The offending value, as the message shows it."""
    allowed: str | None
    """The allowed range, in words."""
    file: str | None
    """The file of a parse error."""
    line: int | None
    """1-based line of a parse error."""
    col: int | None
    """1-based column of a parse error."""

class SimulationError(RuntimeError):
    """A simulation that could not go on, or a model that does not apply to the scene."""

class Scene:
    """A validated scene (DESIGN.md §3): what ``load_scene`` returns and the models take."""

    @property
    def name(self) -> str:
        """The scene's ``name``."""
    @property
    def origin(self) -> str:
        """Where the scene came from: its file, or ``<text>``."""
    def to_ron(self) -> str:
        """The scene as RON text (after overrides), readable by ``load_scene``."""
    def to_dict(self) -> dict[str, Any]:
        """The scene's fields as a dict (enums as ``{"Variant": {...}}``)."""
    def with_overrides(self, overrides: dict[str, Any]) -> Scene:
        """A copy with ``--set``-style overrides applied and validated again."""
    def _to_json(self) -> str: ...
    def _with_overrides(self, overrides_: list[tuple[str, str]]) -> Scene: ...

def load_scene_file(path: str, overrides_: list[tuple[str, str]]) -> Scene: ...
def scene_from_ron(
    text: str, origin: str, overrides_: list[tuple[str, str]], base_dir: str | None = None
) -> Scene: ...
def run(
    scene: Scene, model: str
) -> tuple[str, list[str], bytes, list[tuple[float, str, str]]]: ...
def plan(scene: Scene, distance: float, model: str) -> str: ...
def traverse(
    scene: Scene,
    goal: float,
    tolerance: float | None = None,
    max_hops: int = 10,
    aim: str = "predicted",
    travel_ratio: float | None = None,
    out: str | None = None,
) -> str: ...
def sweep(path: str, jobs: int | None = None, out: str | None = None) -> bytes: ...
def montecarlo(
    path: str,
    overrides_: list[tuple[str, str]],
    samples: int | None = None,
    seed: int | None = None,
    jobs: int | None = None,
    shard: tuple[int, int] | None = None,
    out: str | None = None,
    resume: bool = False,
) -> tuple[str, str]: ...
def merge(out: str, shard_dirs: list[str]) -> tuple[str, str]: ...
