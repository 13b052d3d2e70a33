//! The rotational impedance and the classical law of a URDF arm (docs/model.md §§18.6, 18.7,
//! 19): the new parameters are validated at the edge, naming field, value and range.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use impedance_core::arm::{ArmParams, ARM_SPECS};
use impedance_core::error::ParamError;
use serde_json::json;
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn the_rotational_and_null_space_parameters_are_validated_at_the_edge() {
    let p = ArmParams::build("panda-free", &[]).unwrap();
    assert_eq!(p.impedance.rot_stiffness, [10.0; 3]);
    assert_eq!(p.impedance.rot_damping, [6.0; 3]);
    assert_eq!(p.impedance.rot_mass, [0.1; 3]);
    assert_eq!(p.controller.null_damping, 6.0);
    let set =
        |path: &str, v: serde_json::Value| ArmParams::build("panda-free", &[(path.into(), v)]);
    let p = set("impedance.rot_stiffness", json!([1.0, 2.0, 3.0])).unwrap();
    assert_eq!(p.impedance.rot_stiffness, [1.0, 2.0, 3.0]);
    for (path, value, field, bad) in [
        (
            "impedance.rot_stiffness",
            json!([1.0, -2.0, 3.0]),
            "impedance.rot_stiffness[1]",
            -2.0,
        ),
        (
            "impedance.rot_damping",
            json!([1.0, 2.0, 1e9]),
            "impedance.rot_damping[2]",
            1e9,
        ),
        (
            "impedance.rot_mass",
            json!([0.0, 1.0, 1.0]),
            "impedance.rot_mass[0]",
            0.0,
        ),
        (
            "controller.null_damping",
            json!(-1.0),
            "controller.null_damping",
            -1.0,
        ),
    ] {
        match set(path, value) {
            Err(ParamError::OutOfRange {
                field: f,
                value: v,
                range,
            }) => {
                assert_eq!(f, field);
                assert_eq!(v, bad);
                let spec = ARM_SPECS.iter().find(|s| s.path == path).unwrap();
                assert_eq!(range, spec.range, "{path}");
            }
            other => panic!("{path}: {other:?}"),
        }
    }
    // A wrong type or length names the field too.
    let e = set("impedance.rot_mass", json!([1.0, 1.0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("impedance.rot_mass"), "{e}");
    // Every new name has its unit for `impedance-lab params`.
    for (path, unit) in [
        ("impedance.rot_mass", "kg m^2"),
        ("impedance.rot_damping", "N m s/rad"),
        ("impedance.rot_stiffness", "N m/rad"),
        ("controller.null_damping", "N m s/rad"),
    ] {
        let spec = ARM_SPECS.iter().find(|s| s.path == path).unwrap();
        assert_eq!(spec.unit, unit);
    }
    // A document written before these names existed still reads, with the presets' values.
    let mut doc = serde_json::to_value(ArmParams::preset("panda-free").unwrap()).unwrap();
    let imp = doc["impedance"].as_object_mut().unwrap();
    imp.remove("rot_mass");
    imp.remove("rot_damping");
    imp.remove("rot_stiffness");
    doc["controller"]
        .as_object_mut()
        .unwrap()
        .remove("null_damping");
    let old: ArmParams = serde_json::from_value(doc).unwrap();
    assert_eq!(old, ArmParams::preset("panda-free").unwrap());
}
