//! SRDF, MoveIt's semantic robot description, read into what a robot.toml
//! would otherwise list: the arm groups (their joints), each arm's TCP link
//! and hand (from its end effector), the link pairs whose collisions are
//! disabled, and the home configuration (a `group_state`).
//!
//! Two steps: [`parse`] reads the document and refuses any element,
//! attribute or text kumitate does not know; [`Srdf::resolve`] checks it
//! against the URDF's kinematic model (every joint, link and group named
//! exists, chains run from an ancestor to a descendant) and derives the
//! description. Each error names the element, with its line.

use super::config::FINGERS_PER_HAND;
use super::model::{JointKind, KinematicModel};
use std::collections::BTreeMap;

/// An error: the element (tag, identifying attributes, line) and the reason.
pub type SrdfError = (String, String);

/// One `<group>`: what it lists, in document order.
#[derive(Debug, Clone, Default)]
pub struct Group {
    /// `<chain base_link tip_link>` pairs.
    pub chains: Vec<(String, String)>,
    /// `<joint name>` entries.
    pub joints: Vec<String>,
    /// `<link name>` entries (each stands for its parent joint).
    pub links: Vec<String>,
    /// `<group name>` entries: subgroups.
    pub subgroups: Vec<String>,
    /// The element, for errors.
    pub element: String,
}

/// One `<end_effector>`: a hand hanging from an arm.
#[derive(Debug, Clone)]
pub struct EndEffector {
    /// Its name.
    pub name: String,
    /// The link it hangs from: kumitate's TCP link of the arm.
    pub parent_link: String,
    /// The group of the hand's joints (the two finger joints).
    pub group: String,
    /// The arm group it belongs to, when given.
    pub parent_group: Option<String>,
    /// The element, for errors.
    pub element: String,
}

/// One `<group_state>`: named joint values of a group.
#[derive(Debug, Clone)]
pub struct GroupState {
    /// The state's name ("home").
    pub name: String,
    /// The group it is a state of.
    pub group: String,
    /// Joint name and value (rad or m), in document order.
    pub values: Vec<(String, f64)>,
    /// The element, for errors.
    pub element: String,
}

/// A parsed SRDF, not yet checked against a URDF.
#[derive(Debug, Clone, Default)]
pub struct Srdf {
    /// `<robot name>`: must be the URDF's robot name.
    pub robot_name: String,
    /// Groups by name.
    pub groups: BTreeMap<String, Group>,
    /// End effectors in document order.
    pub end_effectors: Vec<EndEffector>,
    /// `<disable_collisions link1 link2>` pairs and their elements.
    pub disabled_collisions: Vec<(String, String, String)>,
    /// Group states in document order.
    pub group_states: Vec<GroupState>,
    /// `<virtual_joint>` elements (child link, element): fixed ones only.
    pub virtual_joints: Vec<(String, String)>,
}

/// What kumitate takes from an SRDF once it is resolved against the model.
#[derive(Debug, Clone, Default)]
pub struct Description {
    /// Per kumitate arm name: the group's movable joints (chain order) and the TCP link.
    pub arms: BTreeMap<String, (Vec<String>, String)>,
    /// Per kumitate arm name: the hand's finger joints.
    pub grippers: BTreeMap<String, Vec<String>>,
    /// Home values by joint name.
    pub home: BTreeMap<String, f64>,
    /// Link pairs whose collisions are not checked.
    pub skip: Vec<(String, String)>,
}

/// `<tag a="..." b="..."> (line N)` of an element, naming it by its identifying attributes.
fn describe(doc: &roxmltree::Document, node: roxmltree::Node) -> String {
    let mut s = format!("<{}", node.tag_name().name());
    for key in ["name", "group", "link1", "link2", "base_link", "tip_link", "parent_link"] {
        if let Some(v) = node.attribute(key) {
            s += &format!(" {key}=\"{v}\"");
        }
    }
    let line = doc.text_pos_at(node.range().start).row;
    format!("{s}> (line {line})")
}

/// Refuses attributes other than `allowed` and returns the `required` ones' values.
fn attributes<'a>(doc: &roxmltree::Document, node: roxmltree::Node<'a, 'a>, allowed: &[&str], required: &[&str]) -> Result<Vec<&'a str>, SrdfError> {
    for a in node.attributes() {
        if !allowed.contains(&a.name()) {
            return Err((describe(doc, node), format!("unknown attribute \"{}\" (allowed: {})", a.name(), allowed.join(", "))));
        }
    }
    required
        .iter()
        .map(|key| node.attribute(*key).filter(|v| !v.trim().is_empty()).ok_or_else(|| (describe(doc, node), format!("the attribute \"{key}\" is missing or empty"))))
        .collect()
}

/// The element children of `node`; text other than white space is an error.
fn elements<'a>(doc: &roxmltree::Document, node: roxmltree::Node<'a, 'a>) -> Result<Vec<roxmltree::Node<'a, 'a>>, SrdfError> {
    let mut out = Vec::new();
    for c in node.children() {
        if c.is_element() {
            out.push(c);
        } else if c.is_text() && c.text().is_some_and(|t| !t.trim().is_empty()) {
            return Err((describe(doc, node), format!("unexpected text \"{}\"", c.text().unwrap_or_default().trim())));
        }
    }
    Ok(out)
}

/// The SRDF elements kumitate reads (others are refused).
const KNOWN: &str = "group, group_state, end_effector, disable_collisions, virtual_joint (fixed)";

/// Parses SRDF text: every element and attribute must be one kumitate
/// understands. The error names the element and its line.
pub fn parse(text: &str) -> Result<Srdf, SrdfError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| ("document".to_string(), format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err((describe(&doc, root), "the root element of an SRDF is <robot>".into()));
    }
    let name = attributes(&doc, root, &["name"], &["name"])?[0];
    let mut srdf = Srdf { robot_name: name.to_string(), ..Srdf::default() };
    for node in elements(&doc, root)? {
        match node.tag_name().name() {
            "group" => {
                let (name, group) = parse_group(&doc, node)?;
                if srdf.groups.insert(name.clone(), group).is_some() {
                    return Err((describe(&doc, node), format!("a second group called \"{name}\"")));
                }
            }
            "group_state" => srdf.group_states.push(parse_group_state(&doc, node)?),
            "end_effector" => {
                let v = attributes(&doc, node, &["name", "parent_link", "group", "parent_group"], &["name", "parent_link", "group"])?;
                let parent_group = node.attribute("parent_group").map(str::to_string);
                srdf.end_effectors.push(EndEffector { name: v[0].into(), parent_link: v[1].into(), group: v[2].into(), parent_group, element: describe(&doc, node) });
                elements(&doc, node)?.first().map_or(Ok(()), |c| Err((describe(&doc, *c), "unexpected element inside <end_effector>".to_string())))?;
            }
            "disable_collisions" => {
                let v = attributes(&doc, node, &["link1", "link2", "reason"], &["link1", "link2"])?;
                srdf.disabled_collisions.push((v[0].into(), v[1].into(), describe(&doc, node)));
            }
            "virtual_joint" => {
                let v = attributes(&doc, node, &["name", "type", "parent_frame", "child_link"], &["name", "type", "child_link"])?;
                if v[1] != "fixed" {
                    return Err((describe(&doc, node), format!("type \"{}\": kumitate's robot base is fixed (at the scene's robot.pose); only a fixed virtual joint is accepted", v[1])));
                }
                srdf.virtual_joints.push((v[2].into(), describe(&doc, node)));
            }
            other => return Err((describe(&doc, node), format!("unknown or unsupported SRDF element <{other}> (kumitate reads {KNOWN})"))),
        }
    }
    Ok(srdf)
}

fn parse_group(doc: &roxmltree::Document, node: roxmltree::Node) -> Result<(String, Group), SrdfError> {
    let name = attributes(doc, node, &["name"], &["name"])?[0];
    let mut g = Group { element: describe(doc, node), ..Group::default() };
    for c in elements(doc, node)? {
        match c.tag_name().name() {
            "chain" => {
                let v = attributes(doc, c, &["base_link", "tip_link"], &["base_link", "tip_link"])?;
                g.chains.push((v[0].into(), v[1].into()));
            }
            tag @ ("joint" | "link" | "group") => {
                let n = attributes(doc, c, &["name"], &["name"])?[0];
                match tag {
                    "joint" => g.joints.push(n.into()),
                    "link" => g.links.push(n.into()),
                    _ => g.subgroups.push(n.into()),
                }
            }
            other => return Err((describe(doc, c), format!("unknown element <{other}> in a group (chain, joint, link, group are allowed)"))),
        }
        elements(doc, c)?.first().map_or(Ok(()), |e| Err((describe(doc, *e), "unexpected element".to_string())))?;
    }
    Ok((name.to_string(), g))
}

fn parse_group_state(doc: &roxmltree::Document, node: roxmltree::Node) -> Result<GroupState, SrdfError> {
    let v = attributes(doc, node, &["name", "group"], &["name", "group"])?;
    let mut state = GroupState { name: v[0].into(), group: v[1].into(), values: Vec::new(), element: describe(doc, node) };
    for c in elements(doc, node)? {
        if c.tag_name().name() != "joint" {
            return Err((describe(doc, c), "a group_state holds only <joint name value> elements".into()));
        }
        let v = attributes(doc, c, &["name", "value"], &["name", "value"])?;
        let value: f64 = v[1].trim().parse().ok().filter(|x: &f64| x.is_finite()).ok_or_else(|| (describe(doc, c), format!("value \"{}\" is not one finite number", v[1])))?;
        if state.values.iter().any(|(n, _)| n == v[0]) {
            return Err((describe(doc, c), format!("joint \"{}\" is given twice in this state", v[0])));
        }
        state.values.push((v[0].into(), value));
    }
    Ok(state)
}

impl Srdf {
    /// The movable joints of group `name`, in chain and document order (each
    /// once), expanding chains, links (their parent joints) and subgroups.
    pub fn group_joints(&self, model: &KinematicModel, name: &str) -> Result<Vec<String>, SrdfError> {
        self.group_joints_within(model, name, 0)
    }

    fn group_joints_within(&self, model: &KinematicModel, name: &str, depth: usize) -> Result<Vec<String>, SrdfError> {
        let g = self.groups.get(name).ok_or_else(|| (format!("group \"{name}\""), "no such group in the SRDF".to_string()))?;
        if depth > self.groups.len() {
            return Err((g.element.clone(), "its subgroups include the group itself".into()));
        }
        let mut out: Vec<String> = Vec::new();
        let add = |j: usize, out: &mut Vec<String>| {
            let joint = &model.joints[j];
            if joint.kind != JointKind::Fixed && !out.contains(&joint.name) {
                out.push(joint.name.clone());
            }
        };
        for (base, tip) in &g.chains {
            let link = |l: &str| model.link(l).ok_or_else(|| (g.element.clone(), format!("chain: link \"{l}\" is not in the URDF")));
            let (b, t) = (link(base)?, link(tip)?);
            let to_tip = model.chain_to(t);
            let to_base = model.chain_to(b);
            if to_base.len() > to_tip.len() || to_tip[..to_base.len()] != to_base[..] {
                return Err((g.element.clone(), format!("chain: \"{base}\" is not an ancestor of \"{tip}\" in the URDF")));
            }
            to_tip[to_base.len()..].iter().for_each(|&j| add(j, &mut out));
        }
        for j in &g.joints {
            add(model.joint(j).ok_or_else(|| (g.element.clone(), format!("joint \"{j}\" is not in the URDF")))?, &mut out);
        }
        for l in &g.links {
            let link = model.link(l).ok_or_else(|| (g.element.clone(), format!("link \"{l}\" is not in the URDF")))?;
            if let Some(j) = model.links[link].parent_joint {
                add(j, &mut out);
            }
        }
        for s in &g.subgroups {
            if !self.groups.contains_key(s) {
                return Err((g.element.clone(), format!("subgroup \"{s}\" is not a group of the SRDF")));
            }
            for j in self.group_joints_within(model, s, depth + 1)? {
                if !out.contains(&j) {
                    out.push(j);
                }
            }
        }
        Ok(out)
    }

    /// Checks the SRDF against `model` and derives kumitate's description:
    /// `arms` maps kumitate's arm names to SRDF group names; `home_state`
    /// names the group_state(s) of the home configuration.
    pub fn resolve(&self, model: &KinematicModel, arms: &BTreeMap<String, String>, home_state: &str) -> Result<Description, SrdfError> {
        if self.robot_name != model.name {
            return Err((format!("<robot name=\"{}\">", self.robot_name), format!("the URDF's robot is called \"{}\": the SRDF describes another robot", model.name)));
        }
        for (child, element) in &self.virtual_joints {
            if model.link(child) != Some(0) {
                return Err((element.clone(), format!("child_link \"{child}\" is not the URDF's root link \"{}\"", model.links[0].name)));
            }
        }
        // Every group must make sense, used or not.
        for name in self.groups.keys() {
            self.group_joints(model, name)?;
        }
        let mut d = Description::default();
        for (arm, group) in arms {
            let joints = self.group_joints(model, group)?;
            let ee = self.end_effector_of(group)?;
            model.link(&ee.parent_link).ok_or_else(|| (ee.element.clone(), format!("parent_link \"{}\" is not in the URDF", ee.parent_link)))?;
            let fingers = self.group_joints(model, &ee.group).map_err(|(_, reason)| (ee.element.clone(), format!("group \"{}\": {reason}", ee.group)))?;
            let prismatic = fingers.iter().filter(|j| model.joint(j).is_some_and(|i| model.joints[i].kind == JointKind::Prismatic)).count();
            if fingers.len() != FINGERS_PER_HAND || prismatic != FINGERS_PER_HAND {
                return Err((ee.element.clone(), format!("its group \"{}\" has {} movable joint(s) ({}), {prismatic} of them prismatic: kumitate's parallel-jaw hand has {FINGERS_PER_HAND} prismatic finger joints", ee.group, fingers.len(), fingers.join(", "))));
            }
            if let Some(j) = fingers.iter().find(|j| joints.contains(j)) {
                return Err((ee.element.clone(), format!("joint \"{j}\" is in both the hand group \"{}\" and the arm group \"{group}\"", ee.group)));
            }
            d.arms.insert(arm.clone(), (joints, ee.parent_link.clone()));
            d.grippers.insert(arm.clone(), fingers);
        }
        for (a, b, element) in &self.disabled_collisions {
            for l in [a, b] {
                model.link(l).ok_or_else(|| (element.clone(), format!("link \"{l}\" is not in the URDF")))?;
            }
            d.skip.push((a.clone(), b.clone()));
        }
        d.home = self.home(model, home_state)?;
        for (arm, (joints, _)) in &d.arms {
            if let Some(j) = joints.iter().find(|j| !d.home.contains_key(*j)) {
                return Err((format!("<group_state name=\"{home_state}\">"), format!("joint \"{j}\" of arm group \"{}\" has no value", arms.get(arm).map(String::as_str).unwrap_or(arm))));
            }
        }
        Ok(d)
    }

    /// The end effector of arm group `group`: the one whose parent_group is
    /// `group`, else the one hanging from the group's chain tip.
    fn end_effector_of(&self, group: &str) -> Result<&EndEffector, SrdfError> {
        let tips: Vec<&str> = self.groups.get(group).map(|g| g.chains.iter().map(|(_, t)| t.as_str()).collect()).unwrap_or_default();
        let mut found = self.end_effectors.iter().filter(|e| e.parent_group.as_deref() == Some(group) || (e.parent_group.is_none() && tips.contains(&e.parent_link.as_str())));
        let first = found.next().ok_or_else(|| {
            (self.groups.get(group).map(|g| g.element.clone()).unwrap_or_else(|| format!("group \"{group}\"")), "no <end_effector> has this group as its parent_group: kumitate takes the arm's TCP link from its end effector's parent_link".to_string())
        })?;
        if let Some(second) = found.next() {
            return Err((second.element.clone(), format!("a second end effector of group \"{group}\" (the first is \"{}\"): kumitate mounts one hand per arm", first.name)));
        }
        Ok(first)
    }

    /// Joint values of every group_state called `name` (one per group, or
    /// one for a group of both arms); joints given twice must agree.
    fn home(&self, model: &KinematicModel, name: &str) -> Result<BTreeMap<String, f64>, SrdfError> {
        let states: Vec<&GroupState> = self.group_states.iter().filter(|s| s.name == name).collect();
        if states.is_empty() {
            return Err((format!("<group_state name=\"{name}\">"), format!("missing: kumitate's home configuration is the group_state called \"{name}\" (give one per arm group, or name another in robot.toml home_state)")));
        }
        let mut home = BTreeMap::new();
        for s in states {
            let members = self.group_joints(model, &s.group).map_err(|(_, reason)| (s.element.clone(), format!("group \"{}\": {reason}", s.group)))?;
            for (joint, value) in &s.values {
                if !members.contains(joint) {
                    return Err((s.element.clone(), format!("joint \"{joint}\" is not a movable joint of group \"{}\"", s.group)));
                }
                if home.insert(joint.clone(), *value).is_some_and(|v: f64| v != *value) {
                    return Err((s.element.clone(), format!("joint \"{joint}\" has another value in an earlier state called \"{name}\"")));
                }
            }
        }
        Ok(home)
    }
}
