//! The MJCF writer: the robot from our kinematic model (bodies, joints with
//! limits, collision geoms, position actuators, force-limited fingers), the
//! table, and every part as a free body made of its boxes (exact for
//! orthogonal solids, inside the surface otherwise), with the mass and inertia
//! of its true mesh; a fixed part as a static body at its goal.
//! Contact settings follow docs/motion.md (MuJoCo 2.2.2 friction grasps).

use crate::math::{quat_wxyz, Pose, Rotation, Vec3};
use crate::robot::{JointKind, Robot};
use crate::scene::Scene;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder};
use std::fmt::Write;

/// Position gain of the arm, waist and head joints, N m / rad.
pub const ARM_KP: f64 = 4000.0;
/// Joint damping of those joints (the derivative gain), N m s / rad.
pub const ARM_KV: f64 = 60.0;
/// Reflected rotor inertia of geared joints, kg m^2.
pub const ARMATURE: f64 = 0.1;
/// Finger position gain, N / m.
pub const FINGER_KP: f64 = 3000.0;
/// Finger joint damping, N s / m.
pub const FINGER_DAMPING: f64 = 40.0;
/// Reflected inertia of the hand's drive at each finger joint, kg: a
/// parallel gripper moves its fingers through a geared motor and a linkage,
/// so a finger is far heavier along its stroke than its own few grams. It
/// also sets how hard a pad presses into what it holds: MuJoCo's soft
/// contacts yield in proportion to the lighter body's inverse mass, and with
/// 10 g a 20 N squeeze sank the pads 0.4-0.8 mm into a part, deeper than the
/// 0.57 mm slabs of its inner boxes, whose box contacts then pushed along the
/// face instead of across it (the plumber's block's base slid 3 mm in the
/// hand). At 0.3 kg they stay within 0.05 mm of the surface (0.1 to 1 kg
/// all hold the base; 0.3 lands the switch's button nearest its goal).
pub const FINGER_ARMATURE: f64 = 0.3;
/// The suffix of a finger pad's geom name: MuJoCo's box-box contacts of a
/// pad take the pad's face normal (cpp/pad_contacts.h, which matches on it).
/// A box contact picks the axis of least overlap as its normal, so a pad
/// sunk 0.05-0.3 mm into a part got, at every one of the part's inner boxes
/// ending within that depth of the pad's edge, a normal along the held face:
/// the plumber's block's bearing slid 9 mm along the pads in its transfer,
/// pushed by such contacts (up to 700 N) on a 0.58 mm slab of its staircase.
pub const PAD_SUFFIX: &str = "_pad";
/// The MuJoCo geom group of inner boxes (cpp/pad_contacts.h, `kInnerBoxGroup`):
/// the pads' face contacts apply to them only. Exact boxes end where the
/// part's faces end and keep MuJoCo's box-box contacts (the slider of
/// tests/clearing.rs, pushed at 37 N instead of 2 N with face contacts, has
/// exact boxes). Group 1 is drawn by MuJoCo's viewer like group 0.
pub const INNER_BOX_GROUP: i32 = 1;
/// Finger force limit, N.
pub const FINGER_FORCE: f64 = 20.0;

/// Collision bits (MuJoCo's contype and conaffinity: two geoms collide when
/// the contype of either shares a bit with the conaffinity of the other).
/// The table top touches parts only.
pub const TABLE_BIT: i32 = 1;
/// Parts (awake) touch the table, the robot and each other.
pub const PART_BIT: i32 = 2;
/// Robot geoms touch parts only: never the table or each other (the planner
/// keeps the arms off the table, and a link touching another link of the
/// same tree is a joint, not a contact).
pub const ROBOT_BIT: i32 = 4;
/// A sleeping part (waiting for its step, see `Simulation::sleep`) touches
/// the robot and awake parts, either of which wakes it, but not the table it
/// rests on or other sleeping parts.
pub const ASLEEP_BIT: i32 = 8;
/// contype and conaffinity of a sleeping part's geoms.
pub const ASLEEP_MASKS: (i32, i32) = (ASLEEP_BIT, PART_BIT | ROBOT_BIT);
/// The sliding fit of parts against parts, m: their contacts act from this
/// depth on, so a nominal zero clearance between two parts is a fit with up
/// to this much play a side. Without it a part carried flush into a slot of its own
/// height met the slot's edges corner to corner (box-box contacts 45 degrees
/// to the slide, 20-40 N) and jammed, however exactly it was carried (within
/// 1 um and 0.001 degrees); 10 um was not enough, 20 um is (the slider of
/// tests/clearing.rs). The price: a part resting on a part sits 20 um lower.
/// Parts' geoms get it as MuJoCo's `gap` (contacts deeper than margin - gap
/// count), the table as `margin`, which MuJoCo takes as the larger of the
/// pair's: its contacts with parts act at zero depth. The finger pads get no
/// margin, so a pad acts 20 um deep: with the margin, box-box contacts
/// generated within it let the plumber's block's base slide 6.7 mm in the
/// hand as the lift ended (0.09 mm without).
pub const SLIDING_FIT: f64 = 2e-5;

/// The room MuJoCo gets for contacts and constraint rows (`<size nconmax njmax>`).
struct ContactRoom {
    contacts: usize,
    rows: usize,
}

impl ContactRoom {
    /// 500 contacts and 1500 rows, or more for parts of many boxes: a box resting
    /// on a face gives up to four contacts (the inner boxes of a real part with
    /// bolt holes, or of a round one, rest on the table by dozens), each three
    /// to four rows. Four contacts per box, at most 2000 contacts and 6000 rows
    /// (the rows cost time and memory quadratically).
    fn for_scene(scene: &Scene) -> ContactRoom {
        let boxes: usize = scene.parts.iter().map(|p| p.solid.pieces.len()).sum();
        let contacts = (4 * boxes).clamp(500, 2000);
        ContactRoom { contacts, rows: (3 * contacts).clamp(1500, 6000) }
    }
}

/// The body name of a part.
pub fn part_body(name: &str) -> String {
    format!("part_{name}")
}

fn pose_attrs(p: &Pose) -> String {
    let t = p.translation.vector;
    let q = quat_wxyz(&p.rotation);
    format!(r#"pos="{:.9} {:.9} {:.9}" quat="{:.12} {:.12} {:.12} {:.12}""#, t.x, t.y, t.z, q[0], q[1], q[2], q[3])
}

/// The actuated joints, in control order: the joints of the arm groups (in the
/// trajectory's column order), then the four fingers. Other joints (the head)
/// never move in a plan and are written as fixed.
pub fn actuated_joints(robot: &Robot) -> (Vec<String>, Vec<String>) {
    let in_group = |name: &str| robot.arms.iter().any(|a| a.joints.iter().any(|&j| robot.model.joints[j].name == name));
    let arm: Vec<String> = crate::motion::timing::trajectory_joints(robot)
        .iter()
        .map(|&i| robot.model.joints[robot.model.movable[i]].name.clone())
        .filter(|n| in_group(n))
        .collect();
    let mut fingers = Vec::new();
    for side in crate::robot::config::ARM_NAMES {
        fingers.extend(robot.grippers.get(side).cloned().unwrap_or_default());
    }
    (arm, fingers)
}

/// The whole MJCF document. `q0` is the robot's initial configuration (model order).
pub fn write_mjcf(scene: &Scene, robot: &Robot, q0: &[f64]) -> String {
    let m = &robot.model;
    let mut assets = String::new();
    let mut body = String::new();
    let _ = writeln!(body, r#"    <body name="{}" {}>"#, m.links[0].name, pose_attrs(&scene.robot.base));
    robot_body(robot, q0, 0, 3, &mut assets, &mut body);
    let _ = writeln!(body, "    </body>");
    // Parts at their waiting poses, fixed parts at their goals.
    for p in &scene.parts {
        part_xml(p, &mut assets, &mut body);
    }
    document(scene, robot, q0, &assets, &body)
}

/// The robot's link `link` (its geoms) and, nested, every link below it:
/// bodies in tree order (joints are topologically ordered).
fn robot_body(robot: &Robot, q0: &[f64], link: usize, depth: usize, assets: &mut String, out: &mut String) {
    let m = &robot.model;
    let pad = "  ".repeat(depth);
    link_geoms(robot, link, &pad, assets, out);
    for j in m.joints.iter().filter(|j| j.parent == link) {
        let child = &m.links[j.child];
        let actuated = robot.arms.iter().any(|a| a.joints.iter().any(|&g| m.joints[g].name == j.name)) || robot.grippers.values().flatten().any(|f| f == &j.name);
        // A joint no plan moves is frozen at its initial value.
        let frozen = j.q_index.filter(|_| !actuated).map(|i| q0.get(i).copied().unwrap_or(0.0)).unwrap_or(0.0);
        let _ = writeln!(out, r#"{pad}<body name="{}" {}>"#, child.name, pose_attrs(&j.transform(frozen)));
        let a = j.axis;
        match j.kind {
            _ if !actuated => {}
            JointKind::Fixed => {}
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => {
                let kind = if j.kind == JointKind::Prismatic { "slide" } else { "hinge" };
                let finger = robot.grippers.values().flatten().any(|f| f == &j.name);
                let range = if j.kind == JointKind::Continuous { String::new() } else { format!(r#" range="{} {}""#, j.lower, j.upper) };
                let (damping, armature) = if finger { (FINGER_DAMPING, FINGER_ARMATURE) } else { (ARM_KV, ARMATURE) };
                let _ = writeln!(out, r#"{pad}  <joint name="{}" type="{kind}" axis="{} {} {}"{range} damping="{damping}" armature="{armature}"/>"#, j.name, a.x, a.y, a.z);
            }
        }
        robot_body(robot, q0, j.child, depth + 1, assets, out);
        let _ = writeln!(out, "{pad}</body>");
    }
}

/// The collision geoms of one robot link (convex meshes go to `assets`).
fn link_geoms(robot: &Robot, link: usize, pad: &str, assets: &mut String, out: &mut String) {
    let m = &robot.model;
    let l = &m.links[link];
    if l.shapes.is_empty() {
        let _ = writeln!(out, r#"{pad}<inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1e-5"/>"#);
    }
    // Finger pads hold a patch, not a point: torsional friction of a ~2 cm
    // patch (MuJoCo takes the larger coefficient of the two geoms in contact).
    let is_finger = m.joints.iter().any(|j| j.child == link && robot.grippers.values().flatten().any(|f| f == &j.name));
    let class = if is_finger {
        format!(r#"contype="{ROBOT_BIT}" conaffinity="0" priority="1" friction="1 0.02 0.0001" solref="0.005 1" rgba="0.3 0.3 0.3 1""#)
    } else {
        format!(r#"contype="{ROBOT_BIT}" conaffinity="0" rgba="0.8 0.8 0.85 1""#)
    };
    for (k, (pose, shape)) in l.shapes.iter().enumerate() {
        if let Some(b) = shape.as_shape::<Cuboid>() {
            let h = b.half_extents;
            // A finger's pad is named as one: its contacts with boxes take the
            // pad's face normal (cpp/pad_contacts.h).
            let name = if is_finger && k == crate::robot::hand::PAD_SHAPE { format!(r#"name="{}{PAD_SUFFIX}" "#, l.name) } else { String::new() };
            let _ = writeln!(out, r#"{pad}<geom {name}type="box" size="{} {} {}" {} {class}/>"#, h.x, h.y, h.z, pose_attrs(pose));
        } else if let Some(c) = shape.as_shape::<Cylinder>() {
            // parry's cylinders run along y, MuJoCo's along z.
            let p = pose * Pose::from_parts(Default::default(), Rotation::from_axis_angle(&Vec3::x_axis(), -std::f64::consts::FRAC_PI_2));
            let _ = writeln!(out, r#"{pad}<geom type="cylinder" size="{} {}" {} {class}/>"#, c.radius, c.half_height, pose_attrs(&p));
        } else if let Some(s) = shape.as_shape::<Ball>() {
            let _ = writeln!(out, r#"{pad}<geom type="sphere" size="{}" {} {class}/>"#, s.radius, pose_attrs(pose));
        } else if let Some(c) = shape.as_shape::<Capsule>() {
            let _ = writeln!(out, r#"{pad}<geom type="capsule" size="{} {}" {} {class}/>"#, c.radius, c.half_height(), pose_attrs(pose));
        } else if let Some(h) = shape.as_shape::<ConvexPolyhedron>() {
            let name = format!("{}_{k}", l.name);
            let v: Vec<String> = h.points().iter().map(|p| format!("{} {} {}", p.x, p.y, p.z)).collect();
            let _ = writeln!(assets, r#"    <mesh name="{name}" vertex="{}"/>"#, v.join(" "));
            let _ = writeln!(out, r#"{pad}<geom type="mesh" mesh="{name}" {} {class}/>"#, pose_attrs(pose));
        }
    }
}

/// A part: a free body at its waiting pose with the true mesh's inertia and
/// its convex pieces as geoms. A fixed part is a static body (no joint: part
/// of the world, as rigid as its fixture) at its goal.
fn part_xml(p: &crate::scene::Part, assets: &mut String, body: &mut String) {
    if p.fixed {
        let _ = writeln!(body, r#"    <body name="{}" {}>"#, part_body(&p.name), pose_attrs(&p.goal));
    } else {
        let _ = writeln!(body, r#"    <body name="{}" {}>"#, part_body(&p.name), pose_attrs(&p.start));
        let _ = writeln!(body, "      <freejoint/>");
    }
    // Mass and inertia of the true mesh: inner boxes miss a few per cent of it.
    let com = p.solid.unit_mass.center_of_mass;
    let i = p.solid.unit_mass.inertia * p.density;
    let _ = writeln!(
        body,
        r#"      <inertial pos="{:.9} {:.9} {:.9}" mass="{:.9}" fullinertia="{:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e}"/>"#,
        com.x, com.y, com.z, p.mass, i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]
    );
    let rgb = u32::from_str_radix(p.color.trim_start_matches('#'), 16).unwrap_or(0x888888);
    let rgba = format!("{:.3} {:.3} {:.3} 1", ((rgb >> 16) & 255) as f64 / 255.0, ((rgb >> 8) & 255) as f64 / 255.0, (rgb & 255) as f64 / 255.0);
    for (k, piece) in p.solid.pieces.iter().enumerate() {
        let name = format!("{}_{k}", part_body(&p.name));
        // Boxes stay boxes: MuJoCo's box-box collision gives exact face
        // patches where a convex-mesh pair gives a few GJK points.
        let shape = match piece.shape.as_cuboid() {
            Some(b) => {
                let h = b.half_extents;
                format!(r#"type="box" size="{} {} {}" {}"#, h.x, h.y, h.z, pose_attrs(&piece.local))
            }
            None => {
                let v: Vec<String> = piece.hull.vertices.iter().map(|q| format!("{} {} {}", q.x, q.y, q.z)).collect();
                let _ = writeln!(assets, r#"    <mesh name="{name}" vertex="{}"/>"#, v.join(" "));
                format!(r#"type="mesh" mesh="{name}""#)
            }
        };
        let group = if p.solid.decomposition == crate::geometry::Decomposition::InnerBoxes { INNER_BOX_GROUP } else { 0 };
        let _ = writeln!(body, r#"      <geom name="{name}" {shape} group="{group}" contype="{PART_BIT}" conaffinity="{}" gap="{SLIDING_FIT}" rgba="{rgba}"/>"#, TABLE_BIT | PART_BIT | ROBOT_BIT);
    }
    let _ = writeln!(body, "    </body>");
}

/// The document around the bodies: options, room, assets, the table,
/// equalities, actuators and the initial configuration.
fn document(scene: &Scene, robot: &Robot, q0: &[f64], assets: &str, body: &str) -> String {
    let m = &robot.model;
    let t = &scene.table;
    let (arm, fingers) = actuated_joints(robot);
    let mut actuators = String::new();
    for j in &arm {
        let _ = writeln!(actuators, r#"    <position name="{j}" joint="{j}" kp="{ARM_KP}"/>"#);
    }
    for j in &fingers {
        let _ = writeln!(actuators, r#"    <position name="{j}" joint="{j}" kp="{FINGER_KP}" forcerange="-{FINGER_FORCE} {FINGER_FORCE}"/>"#);
    }
    // The 2F-85's fingers are driven by one motor through a linkage: couple
    // each hand's two finger joints, so that a part held between two
    // force-limited pads cannot drift along the closing axis.
    let mut equalities = String::new();
    for side in crate::robot::config::ARM_NAMES {
        if let Some([a, b]) = robot.grippers.get(side).map(|f| f.as_slice()) {
            let _ = writeln!(equalities, r#"    <joint name="{side}_finger_coupling" joint1="{a}" joint2="{b}" polycoef="0 1 0 0 0" solref="0.005 1"/>"#);
        }
    }
    let room = ContactRoom::for_scene(scene);
    let mut keyframe = String::new();
    let names: Vec<&str> = m.movable.iter().map(|&j| m.joints[j].name.as_str()).collect();
    let _ = write!(keyframe, "<!-- initial robot configuration: {} -->", names.iter().zip(q0).map(|(n, v)| format!("{n}={v:.4}")).collect::<Vec<_>>().join(" "));
    format!(
        r#"<mujoco model="kumitate_{name}">
  <!-- Written by kumitate for MuJoCo 2.2.2: {desc} -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="auto"/>
  <!-- jacobian="sparse": the free parts and the two arms are independent blocks of the mass matrix and
       the constraint Jacobian; MuJoCo's default (dense below 60 dofs) spends most of a step on zeros.
       iterations="100" (MuJoCo's default): Newton converges in one to three iterations but for the rare
       contact-rich step; a lower cap (15) left those unconverged, and outcomes then hung on unrelated contacts. -->
  <option timestep="0.0025" cone="elliptic" impratio="100" solver="Newton" iterations="100" tolerance="1e-8" jacobian="sparse" gravity="0 0 -9.81">
    <flag multiccd="enable"/>
  </option>
  <!-- Room for {nconmax} contacts and {njmax} constraint rows: a run that needs more stops and fails
       (MuJoCo 2.2 allocates and clears njmax^2 doubles, so room costs time). -->
  <size njmax="{njmax}" nconmax="{nconmax}"/>
  <visual><global offwidth="960" offheight="720"/></visual>
  <default>
    <geom condim="4" friction="1 0.005 0.0001" solref="0.00625 1" solimp="0.95 0.99 0.001" margin="0" gap="0"/>
  </default>
  <asset>
{assets}  </asset>
  <worldbody>
    <light pos="0.4 0 2.5" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <!-- The floor (a picture only): z = 0, or 0.80 m below a table top lower than 0.80 m (a robot whose root frame is on the table top). -->
    <geom name="floor" type="plane" pos="0 0 {floor}" size="3 3 0.1" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
    <!-- The table top as a plane (its collision is unbounded, its picture the table's size):
         plane-convex contacts are exact and much cheaper than box-mesh ones. -->
    <geom name="table" type="plane" pos="{tx} {ty} {tz}" size="{hx} {hy} 0.1" rgba="0.75 0.6 0.45 1" contype="{TABLE_BIT}" conaffinity="0" margin="{SLIDING_FIT}"/>
    <geom name="table_body" type="box" pos="{tx} {ty} {tb}" size="{hx} {hy} 0.025" rgba="0.7 0.55 0.4 1" contype="0" conaffinity="0"/>
{body}  </worldbody>
  <equality>
{equalities}  </equality>
  <actuator>
{actuators}  </actuator>
  {keyframe}
</mujoco>
"#,
        name = scene.name,
        desc = crate::output::escape(&scene.description),
        nconmax = room.contacts,
        njmax = room.rows,
        tx = t.center[0],
        ty = t.center[1],
        tz = t.height,
        tb = t.height - 0.0251,
        floor = (t.height - 0.80).min(0.0),
        hx = t.size[0] / 2.0,
        hy = t.size[1] / 2.0,
    )
}
