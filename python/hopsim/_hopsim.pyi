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
    """A validated scene (the book's *Scene files*): what ``load_scene`` returns and the models take."""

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
    def _to_json(self) -> str:
        """The scene's fields as JSON text (what ``to_dict`` parses)."""
    def _with_overrides(self, overrides_: list[tuple[str, str]]) -> Scene:
        """A copy with ``(path, RON)`` overrides applied and validated again."""

def load_scene_file(path: str, overrides_: list[tuple[str, str]]) -> Scene:
    """Read, override (``(path, RON)`` pairs) and validate a scene file."""
def scene_from_ron(
    text: str, origin: str, overrides_: list[tuple[str, str]], base_dir: str | None = None
) -> Scene:
    """A scene from RON text; ``origin`` names it in errors, ``base_dir`` resolves a
    heightfield's relative path."""
def run(
    scene: Scene, model: str
) -> tuple[str, list[str], bytes, list[tuple[float, str, str]]]:
    """One model on a scene: the summary's JSON, the trajectory's column names, its rows as
    little-endian f64 bytes, and the events ``(time_s, kind, detail)``."""
def plan(scene: Scene, distance: float, model: str) -> str:
    """``hopsim plan --json``'s object as JSON text."""
def traverse(
    scene: Scene,
    goal: float,
    tolerance: float | None = None,
    max_hops: int = 10,
    aim: str = "predicted",
    travel_ratio: float | None = None,
    out: str | None = None,
) -> str:
    """``hopsim traverse --json``'s object as JSON text; with ``out``, the CLI's files too."""
def sweep(path: str, jobs: int | None = None, out: str | None = None) -> bytes:
    """A sweep file run: its ``results.csv`` as bytes; with ``out``, the plots too."""
def montecarlo(
    path: str,
    overrides_: list[tuple[str, str]],
    samples: int | None = None,
    seed: int | None = None,
    jobs: int | None = None,
    shard: tuple[int, int] | None = None,
    out: str | None = None,
    resume: bool = False,
    fail_fast: bool = False,
) -> tuple[str, str, str]:
    """A Monte Carlo study run: ``samples.csv``, ``statistics.json`` and ``convergence.csv``
    as text."""
def merge(out: str, shard_dirs: list[str]) -> tuple[str, str, str]:
    """Shards merged into ``out``: ``samples.csv``, ``statistics.json`` and
    ``convergence.csv`` as text."""
