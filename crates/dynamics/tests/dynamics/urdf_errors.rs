//! Bad URDFs give a clear error naming the element, and never panic.

use oaca_dynamics::{Model, ModelError};
use proptest::prelude::*;

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

/// A robot `base -> arm` through one joint, with pieces replaceable.
fn robot(arm_inertial: &str, joint: &str) -> String {
    format!(
        r#"<robot name="r"><link name="base"/><link name="arm">{arm_inertial}</link>{joint}</robot>"#
    )
}

fn joint(attrs: &str, body: &str) -> String {
    format!(r#"<joint name="elbow" {attrs}><parent link="base"/><child link="arm"/>{body}</joint>"#)
}

fn revolute(body: &str) -> String {
    joint(
        r#"type="revolute""#,
        &format!(
            r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{body}"#
        ),
    )
}

fn err(xml: &str) -> ModelError {
    match Model::from_urdf_str(xml) {
        Ok(m) => panic!("accepted a bad URDF ({} joints): {xml}", m.nv()),
        Err(e) => e,
    }
}

fn msg(xml: &str) -> String {
    err(xml).to_string()
}

#[test]
fn the_template_is_valid() {
    let m = Model::from_urdf_str(&robot(INERTIAL, &revolute(""))).unwrap();
    assert_eq!(m.nv(), 1);
}

#[test]
fn not_xml() {
    for xml in [
        "",
        "hello",
        "<robot",
        "<robot name='r'><link name='a'></robot>",
        "\u{0}\u{1}binary",
    ] {
        assert!(matches!(err(xml), ModelError::Parse(_)), "{xml:?}");
    }
    assert!(msg("hello").starts_with("not a valid URDF document"));
    assert_eq!(err("<robot name='r'/>"), ModelError::NoLinks);
}

#[test]
fn missing_parent_or_child_link() {
    let xml = robot(
        INERTIAL,
        &revolute("").replace(r#"<parent link="base"/>"#, r#"<parent link="foo"/>"#),
    );
    assert_eq!(
        msg(&xml),
        r#"joint "elbow": parent link "foo" does not exist"#
    );
    let xml = robot(
        INERTIAL,
        &revolute("").replace(r#"<child link="arm"/>"#, r#"<child link="bar"/>"#),
    );
    assert_eq!(
        msg(&xml),
        r#"joint "elbow": child link "bar" does not exist"#
    );
    // No <parent> element at all: urdf-rs's own message.
    let xml = robot(
        INERTIAL,
        &revolute("").replace(r#"<parent link="base"/>"#, ""),
    );
    assert!(matches!(err(&xml), ModelError::Parse(_)));
}

#[test]
fn cycles_and_loops() {
    // a -> b -> a, hanging from nothing: every link has a parent.
    let xml = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(
        msg(xml).starts_with("the joints form a cycle through link"),
        "{}",
        msg(xml)
    );
    // A cycle beside a proper root.
    let xml = r#"<robot name="r"><link name="root"/><link name="a"/><link name="b"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(matches!(err(xml), ModelError::Cycle { .. }), "{}", msg(xml));
    // A joint from a link to itself.
    let xml = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="a"/></joint></robot>"#;
    assert_eq!(msg(xml), r#"the joints form a cycle through link "a""#);
    // A closed loop: one link with two parents.
    let xml = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="a"/><child link="c"/></joint>
        <joint name="j3" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    assert_eq!(
        msg(xml),
        r#"link "c" is the child of two joints, "j2" and "j3" (closed kinematic loops are not supported)"#
    );
}

#[test]
fn two_roots() {
    let xml = format!(
        r#"<robot name="r"><link name="base"/><link name="arm">{INERTIAL}</link><link name="stray"/>{}</robot>"#,
        revolute("")
    );
    assert_eq!(
        msg(&xml),
        r#"the URDF has several root links ("base", "stray"): a robot must be one tree"#
    );
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar", "spherical", "weird"] {
        let xml = robot(INERTIAL, &joint(&format!(r#"type="{kind}""#), ""));
        assert_eq!(
            msg(&xml),
            format!(
                r#"joint "elbow": type "{kind}" is not supported (use revolute, continuous, prismatic or fixed)"#
            ),
        );
    }
}

#[test]
fn zero_axis() {
    let xml = robot(
        INERTIAL,
        &joint(r#"type="continuous""#, r#"<axis xyz="0 0 0"/>"#),
    );
    assert_eq!(msg(&xml), r#"joint "elbow": axis is the zero vector"#);
    // A fixed joint's axis does not matter.
    assert!(Model::from_urdf_str(&robot(
        INERTIAL,
        &joint(r#"type="fixed""#, r#"<axis xyz="0 0 0"/>"#)
    ))
    .is_ok());
}

#[test]
fn negative_mass() {
    let inertial = INERTIAL.replace(r#"<mass value="1"/>"#, r#"<mass value="-2"/>"#);
    assert_eq!(
        msg(&robot(&inertial, &revolute(""))),
        r#"link "arm": mass -2 is negative"#
    );
}

#[test]
fn non_physical_inertia() {
    let inertial = INERTIAL.replace(r#"ixx="0.1""#, r#"ixx="-0.1""#);
    let m = msg(&robot(&inertial, &revolute("")));
    assert!(
        m.starts_with(r#"link "arm": inertia is not positive semi-definite"#),
        "{m}"
    );
    // Positive diagonal but indefinite through a product of inertia.
    let inertial = INERTIAL.replace(r#"ixy="0""#, r#"ixy="0.5""#);
    let m = msg(&robot(&inertial, &revolute("")));
    assert!(
        m.starts_with(r#"link "arm": inertia is not positive semi-definite"#),
        "{m}"
    );
    // Positive definite but impossible: Izz > Ixx + Iyy.
    let inertial = INERTIAL.replace(r#"izz="0.1""#, r#"izz="0.3""#);
    let m = msg(&robot(&inertial, &revolute("")));
    assert!(
        m.starts_with(r#"link "arm": inertia violates the triangle inequality"#),
        "{m}"
    );
    // A point mass (zero inertia) and a massless link are fine.
    let point = r#"<inertial><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    assert!(Model::from_urdf_str(&robot(point, &revolute(""))).is_ok());
    assert!(Model::from_urdf_str(&robot("", &revolute(""))).is_ok());
}

#[test]
fn nan_anywhere_numeric() {
    let cases: Vec<(String, &str)> = vec![
        (
            robot(
                &INERTIAL.replace(r#"value="1""#, r#"value="nan""#),
                &revolute(""),
            ),
            r#"link "arm": mass is NaN"#,
        ),
        (
            robot(
                &INERTIAL.replace(r#"iyz="0""#, r#"iyz="NaN""#),
                &revolute(""),
            ),
            r#"link "arm": inertia iyz is NaN"#,
        ),
        (
            robot(
                &INERTIAL.replace("<mass", r#"<origin xyz="0 nan 0"/><mass"#),
                &revolute(""),
            ),
            r#"link "arm": inertial origin xyz y is NaN"#,
        ),
        (
            robot(
                INERTIAL,
                &revolute(r#"<origin xyz="0 0 0" rpy="NaN 0 0"/>"#),
            ),
            r#"joint "elbow": origin rpy x is NaN"#,
        ),
        (
            robot(
                INERTIAL,
                &joint(r#"type="continuous""#, r#"<axis xyz="0 NaN 1"/>"#),
            ),
            r#"joint "elbow": axis y is NaN"#,
        ),
        (
            robot(
                INERTIAL,
                &revolute("").replace(r#"upper="1""#, r#"upper="nan""#),
            ),
            r#"joint "elbow": limit upper is NaN"#,
        ),
        (
            robot(INERTIAL, &revolute(r#"<dynamics damping="nan"/>"#)),
            r#"joint "elbow": dynamics damping is NaN"#,
        ),
        (
            robot(
                INERTIAL,
                &revolute(r#"<mimic joint="x" multiplier="nan"/>"#),
            ),
            r#"joint "elbow": mimic multiplier is NaN"#,
        ),
        (
            robot(INERTIAL, &revolute(r#"<origin xyz="inf 0 0"/>"#)),
            r#"joint "elbow": origin xyz x is inf"#,
        ),
    ];
    for (xml, expected) in cases {
        assert_eq!(
            msg(&xml),
            format!("{expected} (must be a finite number)"),
            "{xml}"
        );
    }
}

#[test]
fn other_bad_values() {
    let xml = robot(
        INERTIAL,
        &revolute("").replace(r#"lower="-1""#, r#"lower="2""#),
    );
    assert_eq!(
        msg(&xml),
        r#"joint "elbow": lower limit 2 is above upper limit 1"#
    );
    let xml = robot(INERTIAL, &revolute(r#"<dynamics damping="-1"/>"#));
    assert_eq!(
        msg(&xml),
        r#"joint "elbow": dynamics damping -1 is negative"#
    );
    let xml = r#"<robot name="r"><link name="base"/><link name="base"/></robot>"#;
    assert_eq!(msg(xml), r#"two links are named "base""#);
    let xml = format!(
        r#"<robot name="r"><link name="base"/><link name="arm"/><link name="hand"/>{}{}</robot>"#,
        revolute(""),
        revolute("").replace(
            r#"<parent link="base"/><child link="arm"/>"#,
            r#"<parent link="arm"/><child link="hand"/>"#
        )
    );
    assert_eq!(msg(&xml), r#"two joints are named "elbow""#);
}

#[test]
fn missing_file() {
    let e = Model::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(
        e.to_string()
            .starts_with("cannot read URDF file /nonexistent/robot.urdf: "),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    /// Truncated or corrupted versions of a valid URDF load or fail, never panic.
    #[test]
    fn corrupted_urdfs_never_panic(cut in 0usize..2000, pos in 0usize..2000, byte in 0u8..128) {
        let xml = std::fs::read_to_string(crate::common::urdf_path("three_dof.urdf")).unwrap();
        let mut bytes = xml.into_bytes();
        let pos = pos % bytes.len();
        bytes[pos] = byte;
        bytes.truncate(bytes.len() - cut % bytes.len());
        let s = String::from_utf8_lossy(&bytes);
        let _ = Model::from_urdf_str(&s);
    }
}

// Found by the URDF fuzz target (`fuzz/`) and its review.

#[test]
fn an_xml_the_parser_cannot_print_is_an_error_not_a_panic() {
    // urdf-rs re-prints the document with RustyXML, which panicked here.
    let e = err(r#"<t xmlns:xmlns="5"/>"#);
    assert!(matches!(e, ModelError::Parse(_)), "{e:?}");
    assert!(e.to_string().contains("XML reader failed"), "{e}");
    // And the loader still works afterwards, on this thread.
    assert!(Model::from_urdf_str(&robot(INERTIAL, &revolute(""))).is_ok());
}

#[test]
fn a_deeply_nested_document_is_an_error_not_a_stack_overflow() {
    // Unknown elements are skipped by recursion, one level per element: 20 000 levels
    // overflowed the stack, and 200 000 took minutes.
    for n in [65, 20_000, 200_000] {
        let xml = format!(
            r#"<robot name="x"><link name="base">{}{}</link></robot>"#,
            "<a>".repeat(n),
            "</a>".repeat(n)
        );
        let e = err(&xml);
        assert!(e.to_string().contains("nest more than 64 levels"), "{e}");
    }
    // 64 levels in all are a URDF like any other.
    let xml = format!(
        r#"<robot name="x"><link name="base">{}{}</link></robot>"#,
        "<a>".repeat(62),
        "</a>".repeat(62)
    );
    assert!(Model::from_urdf_str(&xml).is_ok());
}

#[test]
fn a_chain_of_more_joints_than_a_model_may_have_is_refused_before_it_is_built() {
    let chain = |n: usize| {
        let mut xml = String::from(r#"<robot name="chain"><link name="l0"/>"#);
        for i in 1..=n {
            xml += &format!(
                r#"<link name="l{i}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/><axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>"#,
                i - 1
            );
        }
        xml + "</robot>"
    };
    let e = err(&chain(1025));
    assert!(
        matches!(
            e,
            ModelError::TooManyJoints {
                count: 1025,
                max: 1024
            }
        ),
        "{e:?}"
    );
    assert_eq!(Model::from_urdf_str(&chain(1024)).unwrap().nv(), 1024);
}

#[test]
fn huge_axes_and_inertias_do_not_overflow_the_checks() {
    // An axis of 1e200: its norm overflowed to ∞ and the stored axis became (0, 0, 0).
    let body =
        r#"<axis xyz="1e200 1e200 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let m = Model::from_urdf_str(&robot(INERTIAL, &joint(r#"type="revolute""#, body))).unwrap();
    let a = m.joints()[0].axis;
    assert!(
        (a.norm() - 1.0).abs() < 1e-15 && (a.x - a.y).abs() < 1e-15,
        "{a:?}"
    );
    // An inertia that is not positive semi-definite, at entries near f64::MAX: the
    // eigenvalue check overflowed and let it through.
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1.7e308" ixy="0" ixz="0" iyy="-1.7e308" iyz="0" izz="1.7e308"/></inertial>"#;
    assert!(matches!(
        err(&robot(inertial, &revolute(""))),
        ModelError::InvalidInertia { .. }
    ));
    // A mass of 1e200 with its centre of mass at 1e200 m: m c² overflows the spatial inertia.
    let inertial = r#"<inertial><origin xyz="0 1e200 0"/><mass value="1e200"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    assert!(matches!(
        err(&robot(inertial, &revolute(""))),
        ModelError::NotFinite { .. }
    ));
}
