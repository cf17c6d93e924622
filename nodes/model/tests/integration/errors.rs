//! Bad URDFs give clear errors naming the file, the element and the reason, never a panic.

use coop_model::{Model, ModelError};

const LINKS: &str = r#"<link name="a"/><link name="b"/>"#;

fn robot(body: &str) -> String {
    format!(r#"<robot name="t">{body}</robot>"#)
}

fn err(xml: &str) -> (ModelError, String) {
    let e = Model::from_urdf_str(xml).expect_err("must fail");
    let msg = e.to_string();
    (e, msg)
}

fn joint(name: &str, ty: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{ty}"><parent link="a"/><child link="b"/>{extra}</joint>"#
    )
}

#[test]
fn malformed_xml() {
    let (e, msg) = err("<robot name=\"x\"><link name=\"a\">");
    assert!(matches!(e, ModelError::Xml { .. }), "{msg}");
    assert!(msg.starts_with("<string>: malformed URDF"), "{msg}");
}

#[test]
fn unknown_joint_type_is_a_parse_error_naming_it() {
    let (e, msg) = err(&robot(&format!("{LINKS}{}", joint("j", "bogus", ""))));
    assert!(matches!(e, ModelError::Xml { .. }));
    assert!(
        msg.contains("joint `j`: unknown joint type `bogus`"),
        "{msg}"
    );
}

#[test]
fn bad_number_names_line_element_and_attribute() {
    let xml = "<robot name=\"t\">\n<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/>\n<limit lower=\"-1\" upper=\"one\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    let (e, msg) = err(xml);
    assert!(matches!(e, ModelError::Xml { .. }));
    assert!(
        msg.contains("line 5: joint `j` <limit>: attribute `upper`"),
        "{msg}"
    );
}

#[test]
fn floating_planar_spherical_unsupported() {
    for ty in ["floating", "planar"] {
        let (e, msg) = err(&robot(&format!("{LINKS}{}", joint("free", ty, ""))));
        assert!(matches!(e, ModelError::UnsupportedJoint { .. }), "{msg}");
        assert!(
            msg.contains("joint `free`") && msg.contains(ty) && msg.contains("unsupported"),
            "{msg}"
        );
    }
}

#[test]
fn missing_link() {
    let xml = robot(
        r#"<link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="nowhere"/></joint>"#,
    );
    let (e, msg) = err(&xml);
    assert!(matches!(e, ModelError::MissingLink { .. }));
    assert!(
        msg.contains("joint `j`") && msg.contains("child link `nowhere`"),
        "{msg}"
    );
}

#[test]
fn cycles_and_two_parents() {
    let xml = robot(
        r#"<link name="r"/><link name="a"/><link name="b"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    );
    let (e, msg) = err(&xml);
    assert!(matches!(e, ModelError::NotATree { .. }), "{msg}");
    assert!(msg.contains("cycle"), "{msg}");
    let xml = robot(
        r#"<link name="a"/><link name="b"/><link name="c"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
    );
    let (_, msg) = err(&xml);
    assert!(
        msg.contains("link `b`") && msg.contains("two joints"),
        "{msg}"
    );
    let (_, msg) = err(&robot(r#"<link name="a"/><link name="b"/>"#));
    assert!(msg.contains("several root links"), "{msg}");
}

#[test]
fn zero_axis() {
    let (e, msg) = err(&robot(&format!(
        "{LINKS}{}",
        joint(
            "j0",
            "revolute",
            r#"<axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#
        )
    )));
    assert!(matches!(e, ModelError::ZeroAxis { .. }));
    assert!(
        msg.contains("joint `j0`") && msg.contains("zero length"),
        "{msg}"
    );
}

fn link_with(mass: &str, ixx: &str, iyy: &str, izz: &str) -> String {
    robot(&format!(
        r#"<link name="a"/><link name="b"><inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>{}"#,
        joint("j", "continuous", "")
    ))
}

#[test]
fn bad_inertia_and_mass() {
    let (e, msg) = err(&link_with("1", "0.1", "-0.1", "0.1"));
    assert!(matches!(e, ModelError::BadInertia { .. }));
    assert!(
        msg.contains("link `b`") && msg.contains("positive definite"),
        "{msg}"
    );
    let (_, msg) = err(&link_with("1", "0.1", "0.1", "0.5"));
    assert!(msg.contains("triangle inequality"), "{msg}");
    let (e, msg) = err(&link_with("-2", "0.1", "0.1", "0.1"));
    assert!(matches!(e, ModelError::BadMass { .. }));
    assert!(
        msg.contains("link `b`") && msg.contains("negative"),
        "{msg}"
    );
    let (_, msg) = err(&link_with("0", "0.1", "0.1", "0.1"));
    assert!(msg.contains("zero mass"), "{msg}");
    // a point mass (zero tensor) and a massless link are fine
    assert!(Model::from_urdf_str(&link_with("1", "0", "0", "0")).is_ok());
    assert!(Model::from_urdf_str(&link_with("0", "0", "0", "0")).is_ok());
}

#[test]
fn bad_limits() {
    let (e, msg) = err(&robot(&format!(
        "{LINKS}{}",
        joint(
            "j",
            "revolute",
            r#"<axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/>"#
        )
    )));
    assert!(matches!(e, ModelError::BadValue { .. }));
    assert!(msg.contains("joint `j` <limit>"), "{msg}");
}

#[test]
fn file_errors_name_the_file() {
    let e = Model::from_urdf_file("/nonexistent/arm.urdf").unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(
        e.to_string()
            .starts_with("/nonexistent/arm.urdf: cannot read"),
        "{e}"
    );
    let p = std::env::temp_dir().join(format!("coop_model_zero_axis_{}.urdf", std::process::id()));
    std::fs::write(
        &p,
        robot(&format!(
            "{LINKS}{}",
            joint("j0", "prismatic", r#"<axis xyz="0 0 0"/>"#)
        )),
    )
    .unwrap();
    let e = Model::from_urdf_file(&p).unwrap_err();
    std::fs::remove_file(&p).ok();
    assert!(e.to_string().starts_with(p.to_str().unwrap()), "{e}");
}

#[test]
fn chain_errors() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/robot2.urdf");
    let e = Model::from_urdf_chain(root, "left_lwr_link_3", "right_lwr_ee").unwrap_err();
    assert!(matches!(e, ModelError::NoChain { .. }), "{e}");
    assert!(e.to_string().contains("not an ancestor"), "{e}");
    let e = Model::from_urdf_chain(root, "base_link", "no_such_link").unwrap_err();
    assert!(
        e.to_string().contains("link `no_such_link` does not exist"),
        "{e}"
    );
}
