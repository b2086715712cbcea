//! Every parse or conversion error names the field at fault as a dotted TOML path: cases
//! from an adversarial review. Two limits are stated where they stand: in the internally
//! tagged `[trajectory]` serde buffers the table, so a bad value inside it is named
//! `trajectory`; a limit list is read through
//! `LimitSource`, so an element's index is lost.
use oaca_lab::config::Experiment;
use oaca_lab::setup::Setup;
use std::path::Path;

const GOOD: &str = oaca_testkit::SMALL_EXPERIMENT;

fn field(text: &str) -> Result<(), (String, String)> {
    let exp = Experiment::from_toml(text, Path::new("."))
        .map_err(|e| (e.path.to_string(), e.message()))?;
    Setup::try_from(&exp).map_err(|e| (e.path.to_string(), e.message()))?;
    Ok(())
}

#[test]
fn every_error_names_its_field() {
    let r = |from: &str, to: &str| {
        let t = GOOD.replace(from, to);
        assert_ne!(t, GOOD, "{from}");
        t
    };
    let wp = |pts: &str| {
        r(
            "kind = \"circle\"\ncenter = [1.0, 0.5]\nradius = 0.5\nperiod = 10.0",
            &format!("kind = \"waypoints\"\nspace = \"joint\"\n{pts}"),
        )
    };
    let cases: Vec<(&str, String, &str)> = vec![
        ("multiline points bad type", wp("points = [\n  [0.0, 0.4, 0.9],\n  [1.0, \"x\", 0.9],\n]"), "trajectory"),
        ("multiline limits bad type", r("[controller]", "[limits]\ntorque = [\n  1.0,\n  \"x\",\n]\n[controller]"), "limits.torque"),
        ("unknown table after others", format!("{GOOD}[colour]\nred = 1\n"), "colour"),
        ("unknown subtable after others", format!("{GOOD}[robot.extra]\nred = 1\n"), "robot.extra"),
        ("no top-level keys", r("name = \"small\"\nduration = 0.5\n", ""), "name"),
        ("inline table bad type", r("[controller]\nkind = \"oaca\"\nalpha = 20.0\n", "").replace("duration = 0.5", "duration = 0.5\ncontroller = { kind = \"oaca\", alpha = \"x\" }"), "controller.alpha"),
        ("inline table missing key", r("[controller]\nkind = \"oaca\"\nalpha = 20.0\n", "").replace("duration = 0.5", "duration = 0.5\ncontroller = { kind = \"oaca\" }"), "controller.alpha"),
        ("inline table unknown key", r("[controller]\nkind = \"oaca\"\nalpha = 20.0\n", "").replace("duration = 0.5", "duration = 0.5\ncontroller = { kind = \"oaca\", alpha = 20.0, gain = 1 }"), "controller.gain"),
        ("missing alpha", r("alpha = 20.0\n", ""), "controller.alpha"),
        ("missing radius", r("radius = 0.5\n", ""), "trajectory.radius"),
        ("header trailing comment", r("[controller]", "[controller]  # the law").replace("alpha = 20.0", "alpha = \"ten\""), "controller.alpha"),
        ("no equals", r("alpha = 20.0", "alpha 20.0"), "controller.alpha"),
        ("duplicate key", r("alpha = 20.0", "alpha = 20.0\nalpha = 30.0"), "controller.alpha"),
        ("duplicate table", format!("{GOOD}[controller]\nkind = \"pd\"\n"), "controller"),
        ("dotted top key", r("[controller]\nkind = \"oaca\"\nalpha = 20.0\n", "").replace("duration = 0.5", "duration = 0.5\ncontroller.kind = \"oaca\"\ncontroller.alpha = \"x\""), "controller.alpha"),
        ("dotted key in table", r("[controller]\nkind = \"oaca\"\nalpha = 20.0\n", "").replace("[trajectory]", "[trajectory]\n").replace("duration = 0.5", "duration = 0.5\n[robot]\nmodel = \"two-link\"\n").replace("[robot]", "[robot]\nfoo.bar = 1"), "robot.foo"),
        ("array of tables", format!("{GOOD}[[initial.q]]\na = 1\n"), "initial.q[0]"),
        ("bad value after comment line", r("alpha = 20.0", "# gain\nalpha = \"ten\""), "controller.alpha"),
        ("value with trailing comment", r("alpha = 20.0", "alpha = \"ten\" # = gain"), "controller.alpha"),
        ("key in multiline string value", r("name = \"small\"", "name = \"\"\"\nsmall\nalpha = 3\n\"\"\"\nbogus = 1"), "bogus"),
        ("bad char in comment", r("alpha = 20.0", "alpha = 20.0 # \u{1}"), "controller.alpha"),
        // A syntax error in an array's row names the array, not the row.
        ("bad number in a row", wp("points = [\n  [0.0, 0.4, 0.9],\n  [1.0, O.5, 0.9],\n]"), "trajectory.points"),
        ("nan times", wp("points = [[nan, 0.4, 0.9]]"), "trajectory.points[0]"),
        ("not increasing", wp("points = [[0.0, 0.4, 0.9], [1.0, 0.4, 0.9], [0.5, 0.4, 0.9]]"), "trajectory.points[2]"),
        ("inf value", wp("points = [[0.0, inf, 0.9]]"), "trajectory.points[0]"),
        ("interp bad", wp("interpolation = \"cubic\"\npoints = [[0.0, 0.4, 0.9]]"), "trajectory"),
        ("space bad", r("kind = \"oaca\"", "kind = \"oaca\"\nspace = \"cartesian\""), "controller.space"),
        ("limits torque as table", r("[controller]", "[limits]\ntorque = { a = 1 }\n[controller]"), "limits.torque"),
        ("substeps neg", r("duration = 0.5", "duration = 0.5\nsubsteps = -1"), "substeps"),
        ("substeps float", r("duration = 0.5", "duration = 0.5\nsubsteps = 2.5"), "substeps"),
        ("substeps huge", r("duration = 0.5", "duration = 0.5\nsubsteps = 99999999999999999999"), "substeps"),
        ("output empty", r("duration = 0.5", "duration = 0.5\noutput = \"\""), "output"),
        ("output wrong type", r("duration = 0.5", "duration = 0.5\noutput = 3"), "output"),
        ("robot model bad", r("duration = 0.5", "duration = 0.5\n[robot]\nmodel = \"ur5\""), "robot.model"),
        ("robot urdf missing", r("duration = 0.5", "duration = 0.5\n[robot]\nurdf = \"nope.urdf\""), "robot.urdf"),
        ("CRLF bad", r("alpha = 20.0", "alpha = \"x\"").replace('\n', "\r\n"), "controller.alpha"),
        ("name non-string", r("name = \"small\"", "name = 3"), "name"),
        ("initial error string", r("error = [0.2]", "error = \"big\""), "initial.error"),
        ("gravity elem", r("duration = 0.5", "duration = 0.5\n[robot]\ngravity = [0.0, nan, 0.0]"), "robot.gravity[1]"),
        ("center nan", r("center = [1.0, 0.5]", "center = [1.0, nan]"), "trajectory.center[1]"),
        ("phase nan", r("period = 10.0", "period = 10.0\nphase = nan"), "trajectory.phase"),
        ("trajectory missing kind", r("kind = \"circle\"\n", ""), "trajectory.kind"),
        ("controller kind missing", r("kind = \"oaca\"\n", ""), "controller.kind"),
        ("trajectory not table", r("[trajectory]\nkind = \"circle\"\ncenter = [1.0, 0.5]\nradius = 0.5\nperiod = 10.0\n", "").replace("duration = 0.5", "duration = 0.5\ntrajectory = 3"), "trajectory"),
        ("error in table after empty line", r("[initial]\n", "[initial]\n\n\n").replace("error = [0.2]", "error = [0.2,]]"), "initial.error"),
        // A key that is not bare is shown quoted, as TOML writes it.
        ("unicode key", r("alpha = 20.0", "alpha = 20.0\nälpha = 1"), "controller.\"älpha\""),
        ("quoted dotted key", format!("\"controller.alpha\" = 1\n{GOOD}"), "\"controller.alpha\""),
        ("empty key", format!("\"\" = 1\n{GOOD}"), "\"\""),
        ("bad char in a comment line", r("[initial]", "[initial]\n# \u{1}"), "initial"),
        ("accel_bound empty for pd", r("kind = \"oaca\"", "kind = \"pd\"\naccel_bound = []"), "controller.accel_bound"),
        ("ij gain underflows", r("kind = \"oaca\"\nalpha = 20.0", "kind = \"ij-pd\"\nalpha = 1e-300"), "controller.alpha"),
        ("header whitespace inside", r("[controller]", "[ controller ]").replace("alpha = 20.0", "alpha = \"ten\""), "controller.alpha"),
        ("dotted header", format!("{GOOD}[plant.x]\ny = 1\n"), "plant.x"),
        ("key with tab", r("alpha = 20.0", "alpha\t= \"ten\""), "controller.alpha"),
        ("integer overflow", r("alpha = 20.0", "alpha = 99999999999999999999"), "controller.alpha"),
        ("unclosed string", r("name = \"small\"", "name = \"small"), "name"),
        ("unclosed array at eof", format!("{GOOD}[limits]\ntorque = [1.0,"), "limits.torque"),
        ("payload inf", r("[initial]", "[plant]\npayload = inf\n[initial]"), "plant.payload"),
        ("damping nan", r("[initial]", "[plant]\ndamping = [1.0, nan]\n[initial]"), "plant.damping[1]"),
        ("accel nan", r("alpha = 20.0", "alpha = 20.0\naccel_bound = [nan]"), "controller.accel_bound[0]"),
        ("margin nan", r("alpha = 20.0", "alpha = 20.0\nmargin = nan"), "controller.margin"),
        ("disturbance nan", r("alpha = 20.0", "alpha = 20.0\ndisturbance = nan"), "controller.disturbance[0]"),
        ("disturbance negative", r("alpha = 20.0", "alpha = 20.0\ndisturbance = [1.0, -1.0]"), "controller.disturbance[1]"),
        ("disturbance for pd", r("kind = \"oaca\"", "kind = \"pd\"\ndisturbance = 1.0"), "controller.disturbance"),
        ("disturbance for ij-pid", r("kind = \"oaca\"", "kind = \"ij-pid\"\ndisturbance = 1.0"), "controller.disturbance"),
        ("disturbance beyond the margin's bound", r("alpha = 20.0", "alpha = 20.0\naccel_bound = [10.0]\nmargin = 0.2\ndisturbance = 8.0"), "controller.disturbance"),
        ("disturbance beyond one axis' bound", r("alpha = 20.0", "alpha = 20.0\naccel_bound = [10.0, 30.0]\ndisturbance = 20.0"), "controller.disturbance[0]"),
        ("disturbance too many", r("alpha = 20.0", "alpha = 20.0\ndisturbance = [1.0, 2.0, 3.0]"), "controller.disturbance"),
        ("disturbance not a number", r("alpha = 20.0", "alpha = 20.0\ndisturbance = \"big\""), "controller.disturbance"),
        ("disturbance ok", r("alpha = 20.0", "alpha = 20.0\naccel_bound = [100.0]\ndisturbance = [5.0, 10.0]"), "-"),
        ("plan_floor for pd", r("kind = \"oaca\"", "kind = \"pd\"\nplan_floor = true"), "controller.plan_floor"),
        ("plan_floor in task space", r("alpha = 20.0", "alpha = 20.0\nspace = \"task\"\nplan_floor = true"), "controller.plan_floor"),
        ("plan_floor not a bool", r("alpha = 20.0", "alpha = 20.0\nplan_floor = 1"), "controller.plan_floor"),
        ("plan_floor ok", r("alpha = 20.0", "alpha = 20.0\nplan_floor = true\ndisturbance = 0.5"), "-"),
        ("tolerance inf", r("alpha = 20.0", "alpha = 20.0\nposition_tolerance = inf"), "controller.position_tolerance"),
        ("damping joint", r("alpha = 20.0", "alpha = 20.0\ndamping = 0.1"), "controller.damping"),
        ("velocity inf ok?", r("[controller]", "[limits]\nvelocity = [inf, inf]\n[controller]"), "-"),
        ("torque inf", r("[controller]", "[limits]\ntorque = [inf, 5.0]\n[controller]"), "limits.torque[0]"),
        ("position huge", r("[controller]", "[limits]\nposition = [[-1e308, 1e308], [-1e308, 1e308]]\n[controller]"), "-"),
        ("mass scale huge", r("[initial]", "[plant]\nmass_scale = 1e308\n[initial]"), "-"),
        ("payload huge", r("[initial]", "[plant]\npayload = 1e308\n[initial]"), "-"),
    ];
    let mut bad = 0;
    for (what, text, want) in &cases {
        let got = field(text);
        let ok = match (&got, *want) {
            (Ok(()), "-") => true,
            (Err((f, _)), w) => f == w,
            _ => false,
        };
        if !ok {
            bad += 1;
        }
        println!(
            "{} {what}: want {want:?}, got {got:?}",
            if ok { "ok " } else { "BAD" }
        );
    }
    println!("{bad} of {} bad", cases.len());
    assert_eq!(bad, 0, "errors that do not name their field");
}
