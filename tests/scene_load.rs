use hopsim::prelude::*;
use std::path::Path;

#[test]
fn shipped_scene_loads() {
    let s = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[]).unwrap();
    assert_eq!(s.hopper.mass, 2.3);
    let s = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[
            Override::parse("maneuver.brake.torque=2.5").unwrap(),
            Override::parse("environment.slope_deg=15").unwrap(),
        ],
    )
    .unwrap();
    assert_eq!(s.maneuver.brake, Brake::Constant { torque: 2.5 });
    assert_eq!(s.environment.slope_deg, 15.0);
    let s = hopsim::analytic::summarize(&s);
    println!("{s:?}");
}
