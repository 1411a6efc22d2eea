//! `Machine`: the family read from a geometry file, encoder readings through the offsets, IK
//! and FK of both families against the models they wrap, and the thesis's printed line path.

use tau_kin::links::{LinkGeometry, LinkModel, NOMINAL_LINKS_JSON};
use tau_kin::thesis::THESIS_GEOMETRY_JSON;
use tau_kin::{AngleReading, Config, Family, KinError, Machine, ThesisModel, Vec3};

const C111: Config = Config::THESIS_DEFAULT;

/// The nominal machine with encoder offsets of +1, +2 and -3 mm.
fn with_offsets() -> Machine {
    let mut g = LinkGeometry::nominal();
    for (tr, e) in g.tracks.iter_mut().zip([1e-3, 2e-3, -3e-3]) {
        tr.encoder_offset = e;
    }
    Machine::Links(LinkModel::new(g).unwrap())
}

#[test]
fn a_geometry_file_with_tracks_is_a_6_link_machine_and_any_other_a_thesis_machine() {
    let links = Machine::from_json_str(NOMINAL_LINKS_JSON, AngleReading::Radians).unwrap();
    assert_eq!(links.family(), Family::Links);
    assert!(links.as_links().is_some() && links.as_thesis().is_none());
    assert!(links.has_orientation());
    let thesis = Machine::from_json_str(THESIS_GEOMETRY_JSON, AngleReading::Radians).unwrap();
    assert_eq!(thesis.family(), Family::Thesis);
    assert!(thesis.as_thesis().is_some() && thesis.as_links().is_none());
    assert!(!thesis.has_orientation());
    assert_eq!(
        (Family::Thesis.to_string(), Family::Links.as_str()),
        ("thesis".to_string(), "links")
    );
}

#[test]
fn written_geometry_reads_back_as_the_same_machine_and_ends_with_a_newline() {
    for m in [with_offsets(), Machine::thesis(AngleReading::ThesisDegrees)] {
        let text = m.to_json_string();
        assert!(text.ends_with('\n'));
        let again = Machine::from_json_str(&text, AngleReading::ThesisDegrees).unwrap();
        assert_eq!(again.to_json_string(), text);
        assert_eq!(again.family(), m.family());
    }
}

#[test]
fn text_that_is_not_json_names_the_file_as_the_field() {
    match Machine::from_json_str("{ not json", AngleReading::Radians) {
        Err(KinError::InvalidGeometry { field, .. }) => assert_eq!(field, "(file)"),
        other => panic!("expected InvalidGeometry, got {other:?}"),
    }
}

#[test]
fn readings_are_cart_positions_plus_the_offsets_and_back() {
    let m = with_offsets();
    let q = Vec3::new(0.5, 0.6, 0.7);
    let r = m.encoder_readings(&q);
    assert_eq!(r, Vec3::new(0.5 + 1e-3, 0.6 + 2e-3, 0.7 - 3e-3));
    assert!((m.positions_from_readings(&r) - q).norm() < 1e-15);
    let thesis = Machine::thesis(AngleReading::Radians);
    assert_eq!(thesis.encoder_readings(&q), q);
    assert_eq!(thesis.positions_from_readings(&q), q);
}

#[test]
fn ik_and_fk_are_those_of_the_wrapped_6_link_model() {
    let m = with_offsets();
    let model = m.as_links().unwrap();
    let t = Vec3::new(1.4, 0.2, 1.1);
    let (q, pose) = model.ik(&t, C111).unwrap();
    assert_eq!(m.ik(&t, C111).unwrap(), q);
    let joints = m.ik_joints(&t, C111).unwrap();
    assert_eq!(joints.q, q);
    assert_eq!(joints.readings, model.geometry().encoder_readings(&q));
    assert_eq!(joints.rotation, Some(pose.rotation_vector()));

    let near = m.default_fk_start();
    let back = m.fk_pose(&q, C111, &near).unwrap();
    assert!((back.tcp - t).norm() < 1e-10);
    assert_eq!(back.tcp, m.fk(&q, C111, &near).unwrap());
    assert_eq!(
        back.rotation,
        Some(model.fk(&q, C111, Some(&near)).unwrap().rotation_vector())
    );
    let all = m.fk_all(&q, C111, &near).unwrap();
    assert_eq!(all[0].0, back);
    assert!((all[0].1 - (back.tcp - near).norm()).abs() < 1e-15);
}

#[test]
fn the_thesis_machine_reproduces_the_printed_line_path_point() {
    // Printed: (1.4, 0.3, 1.125) -> q1 = 0.4357, q3 = 0.8090 in the thesis's reading.
    let m = Machine::thesis(AngleReading::ThesisDegrees);
    let t = Vec3::new(1.4, 0.3, 1.125);
    let joints = m.ik_joints(&t, C111).unwrap();
    assert!((joints.q[0] - 0.4357).abs() < 5e-5 && (joints.q[2] - 0.8090).abs() < 5e-5);
    assert_eq!((joints.readings, joints.rotation), (joints.q, None));
    let thesis = ThesisModel::thesis(AngleReading::ThesisDegrees);
    let near = Vec3::new(1.4, 0.3, 1.1);
    assert_eq!(
        m.fk(&joints.q, C111, &near).unwrap(),
        thesis.fk(&joints.q, C111, Some(&near)).unwrap()
    );
    let all = m.fk_all(&joints.q, C111, &near).unwrap();
    let expected = thesis.fk_all(&joints.q, C111, Some(&near));
    assert_eq!(all.len(), expected.len());
    for ((pose, d), s) in all.iter().zip(&expected) {
        assert_eq!((pose.tcp, pose.rotation, *d), (s.tcp, None, s.distance));
    }
}

#[test]
fn the_thesis_pose_check_applies_the_condition_limit() {
    let m = Machine::thesis(AngleReading::Radians);
    let t = Vec3::new(1.4, 0.3, 1.1);
    let (q, j) = m.kinematic_jacobian(&t, C111).unwrap();
    let sv = j.svd(false, false).singular_values;
    let condition = sv.max() / sv.min();
    assert_eq!(m.check_pose(&t, C111, condition * 1.001).unwrap(), q);
    match m.check_pose(&t, C111, condition * 0.999) {
        Err(KinError::IllConditioned { condition: c, .. }) => {
            assert!((c - condition).abs() < 1e-9 * condition)
        }
        other => panic!("expected IllConditioned, got {other:?}"),
    }
    assert!(matches!(
        m.check_pose(&t, C111, f64::NAN),
        Err(KinError::NotFinite { .. })
    ));
}
