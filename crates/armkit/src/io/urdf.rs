//! URDF 1.0 (the ROS Unified Robot Description Format) read into a [`ModelBuilder`].
//!
//! The parser turns text into [`LinkSpec`]s and [`JointSpec`]s; the builder does the tree logic (root,
//! cycles, fixed-joint merging, mimic joints, chain extraction). Read: `<robot name>`; `<link name>` with
//! `<inertial>` (`<origin xyz rpy>`, `<mass value>`, `<inertia ixx ixy ixz iyy iyz izz>`) and the
//! `<mesh filename>` of each `<visual>`; `<joint name type>` with `<origin xyz rpy>`, `<parent link>`,
//! `<child link>`, `<axis xyz>` (default `1 0 0`), `<limit lower upper effort velocity>`,
//! `<mimic joint multiplier offset>` and `<dynamics damping friction>`. Everything else (`<transmission>`,
//! `<gazebo>`, `<material>`, collision geometry, unknown elements) is ignored.
//!
//! Errors: anything wrong inside one element (XML syntax, a bad number, a missing attribute or element,
//! an unknown joint type, a duplicate name, a joint naming a link that does not exist) is an
//! [`Error::Urdf`] naming the line and the element; tree-level problems (several roots, a cycle, a link
//! with two parents) are the builder's [`Error::Model`]; floating and planar joints are
//! [`Error::Unsupported`]. Documents with a DTD are rejected (no entity expansion at all).

use std::collections::HashMap;

use roxmltree::{Document, Node, ParsingOptions};

use crate::math::{Mat3, Real, Vec3};
use crate::model::{InertialSpec, JointSpec, JointType, LinkSpec, Model, ModelBuilder};
use crate::spatial::Se3;
use crate::{Error, Result};

/// Parses a URDF document into a [`ModelBuilder`] (no default end effector is set).
///
/// Limits follow the URDF specification: revolute and prismatic joints need a `<limit>`; its missing
/// `lower`/`upper` are 0; a missing `effort`/`velocity` means no limit (`+inf`); continuous joints ignore
/// `lower`/`upper`. `<mimic>` defaults to multiplier 1, offset 0; `<dynamics>` to damping and friction 0.
/// Every number must be finite.
pub fn parse_urdf(xml: &str) -> Result<ModelBuilder> {
    if xml.len() > MAX_URDF_BYTES {
        return Err(Error::Urdf {
            element: "the document".into(),
            message: format!(
                "is {:.1} MiB, more than armkit's limit of {} MiB",
                xml.len() as f64 / (1 << 20) as f64,
                MAX_URDF_BYTES >> 20
            ),
        });
    }
    check_nesting(xml)?;
    let options = ParsingOptions { allow_dtd: false, ..ParsingOptions::default() };
    let doc = Document::parse_with_options(xml, options).map_err(|e| Error::Urdf {
        element: format!("line {}", e.pos().row),
        message: format!("malformed XML: {e}"),
    })?;
    let p = Parser { doc: &doc };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(p.err(robot, "the root element", format!("is <{}>, expected <robot>", robot.tag_name().name())));
    }
    let name = p.name_of(robot, "<robot>")?;
    let mut builder = ModelBuilder::new(name);
    // element name -> its node, to report duplicates with both lines
    let mut link_nodes: HashMap<&str, Node> = HashMap::new();
    let mut joint_nodes: Vec<Node> = Vec::new();
    for child in robot.children().filter(|n| n.is_element()) {
        match child.tag_name().name() {
            "link" => {
                let link = p.link(child)?;
                if let Some(first) = link_nodes.insert(child.attribute("name").unwrap_or_default(), child) {
                    return Err(p.duplicate(child, first, "link", &link.name));
                }
                builder.add_link(link);
            }
            "joint" => {
                builder.add_joint(p.joint(child)?);
                joint_nodes.push(child);
            }
            _ => {}
        }
    }
    if builder.links.is_empty() {
        return Err(p.err(robot, &format!("robot '{}'", builder.name), "has no <link>".into()));
    }
    let mut joint_seen: HashMap<&str, Node> = HashMap::new();
    for (joint, &node) in builder.joints.iter().zip(&joint_nodes) {
        if let Some(first) = joint_seen.insert(joint.name.as_str(), node) {
            return Err(p.duplicate(node, first, "joint", &joint.name));
        }
        for (what, link) in [("parent", &joint.parent), ("child", &joint.child)] {
            if !link_nodes.contains_key(link.as_str()) {
                let hint = crate::model::suggest(link, builder.links.iter().map(|l| l.name.as_str()));
                return Err(p.err(
                    node,
                    &format!("joint '{}' <{what} link>", joint.name),
                    format!("names link '{}', which is not declared{hint}", clip(link)),
                ));
            }
        }
    }
    Ok(builder)
}

/// Parses a URDF document and builds its model: the whole tree, or the chain from link `base` to link
/// `tip` (see [`ModelBuilder::build_chain`]). The default end effector is `tip` when given, else the
/// deepest leaf link.
pub fn model_from_urdf(xml: &str, base: Option<&str>, tip: Option<&str>) -> Result<Model> {
    parse_urdf(xml)?.build_chain(base, tip)
}

/// The largest URDF document accepted: 16 MiB (a 20,000-link chain is about 2.6 MiB; real robots are
/// well under 1 MiB, their meshes being separate files). Parsing takes about 11 bytes of memory per byte
/// of text (measured in `tests/big_models.rs`), so this bounds a hostile document to about 200 MB.
pub const MAX_URDF_BYTES: usize = 16 << 20;

/// The deepest element nesting accepted. URDF needs about 5 levels; the XML parser recurses once per
/// level, so unbounded nesting would overflow the stack.
pub const MAX_NESTING: usize = 256;

/// Rejects documents whose elements nest deeper than [`MAX_NESTING`], in one linear pass that follows
/// XML's lexical rules far enough to count start and end tags (comments, CDATA, processing instructions
/// and quoted attribute values are skipped). It runs before the recursive XML parser sees the text.
fn check_nesting(xml: &str) -> Result<()> {
    let b = xml.as_bytes();
    // the index just past the first `pat` at or after `from` (the end of the text when there is none)
    let past = |from: usize, pat: &[u8]| -> usize {
        let from = from.min(b.len());
        b[from..].windows(pat.len()).position(|w| w == pat).map_or(b.len(), |p| from + p + pat.len())
    };
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(p) = b[i..].iter().position(|&c| c == b'<') {
        let s = i + p;
        let rest = &b[s..];
        i = if rest.starts_with(b"<!--") {
            past(s + 4, b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            past(s + 9, b"]]>")
        } else if rest.starts_with(b"<?") {
            past(s + 2, b"?>")
        } else if rest.starts_with(b"<!") {
            s + 2 // a declaration (DTDs are rejected by the parser)
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            past(s + 2, b">")
        } else {
            // a start tag: up to the first '>' outside quotes; `/>` closes it at once
            let mut k = s + 1;
            let mut quote = None;
            while k < b.len() {
                let c = b[k];
                match quote {
                    Some(q) if c == q => quote = None,
                    Some(_) => {}
                    None if c == b'"' || c == b'\'' => quote = Some(c),
                    None if c == b'>' => break,
                    None => {}
                }
                k += 1;
            }
            if !(k < b.len() && b[k - 1] == b'/') {
                depth += 1;
                if depth > MAX_NESTING {
                    let line = 1 + b[..s].iter().filter(|&&c| c == b'\n').count();
                    return Err(Error::Urdf {
                        element: format!("line {line}"),
                        message: format!("elements nest deeper than {MAX_NESTING} levels"),
                    });
                }
            }
            k + 1
        };
        if i >= b.len() {
            break;
        }
    }
    Ok(())
}

/// Longest attribute text echoed in an error message (characters).
const ECHO_CHARS: usize = 40;

/// `s` cut to [`ECHO_CHARS`] characters, with an ellipsis when cut.
fn clip(s: &str) -> String {
    match s.char_indices().nth(ECHO_CHARS) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

/// Exactly `N` whitespace-separated finite numbers.
fn parse_reals<const N: usize>(text: &str) -> std::result::Result<[Real; N], String> {
    let mut out = [0.0; N];
    let mut count = 0;
    let bad = || format!("expected {N} finite number{}, got '{}'", if N == 1 { "" } else { "s" }, clip(text));
    for token in text.split_ascii_whitespace() {
        if count == N {
            return Err(bad());
        }
        match token.parse::<Real>() {
            Ok(v) if v.is_finite() => out[count] = v,
            _ => return Err(bad()),
        }
        count += 1;
    }
    if count != N {
        return Err(bad());
    }
    Ok(out)
}

/// The first child element of `node` called `tag`.
fn first_child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|n| n.is_element() && n.tag_name().name() == tag)
}

struct Parser<'a, 'input> {
    doc: &'a Document<'input>,
}

impl<'a, 'input: 'a> Parser<'a, 'input> {
    /// The 1-based line of a node (computed only on the error path: it scans the text).
    fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }

    fn err(&self, node: Node, element: &str, message: String) -> Error {
        Error::Urdf { element: format!("line {}, {element}", self.line(node)), message }
    }

    fn duplicate(&self, node: Node, first: Node, kind: &str, name: &str) -> Error {
        self.err(
            node,
            &format!("{kind} '{}'", clip(name)),
            format!("is declared twice (first at line {})", self.line(first)),
        )
    }

    /// The non-empty `name` attribute of `node`; `what` names the element in the error.
    fn name_of(&self, node: Node<'a, 'input>, what: &str) -> Result<&'a str> {
        match node.attribute("name") {
            Some(n) if !n.is_empty() => Ok(n),
            Some(_) => Err(self.err(node, what, "has an empty name attribute".into())),
            None => Err(self.err(node, what, "has no name attribute".into())),
        }
    }

    /// Attribute `attr` of `node` as `N` numbers, `default` when absent.
    fn reals<const N: usize>(&self, node: Node, owner: &str, attr: &str, default: [Real; N]) -> Result<[Real; N]> {
        match node.attribute(attr) {
            None => Ok(default),
            Some(text) => parse_reals::<N>(text)
                .map_err(|m| self.err(node, &format!("{owner} <{} {attr}>", node.tag_name().name()), m)),
        }
    }

    /// Attribute `attr` of `node` as one number, `default` when absent.
    fn real(&self, node: Node, owner: &str, attr: &str, default: Real) -> Result<Real> {
        Ok(self.reals::<1>(node, owner, attr, [default])?[0])
    }

    /// Attribute `attr` of `node` as one number; an error when absent.
    fn required_real(&self, node: Node, owner: &str, attr: &str) -> Result<Real> {
        if node.attribute(attr).is_none() {
            let el = format!("{owner} <{}>", node.tag_name().name());
            return Err(self.err(node, &el, format!("has no {attr} attribute")));
        }
        self.real(node, owner, attr, 0.0)
    }

    /// The `<origin xyz rpy>` child of `node` (identity when absent): `parent_from_child`.
    fn origin(&self, node: Node, owner: &str) -> Result<Se3> {
        match first_child(node, "origin") {
            None => Ok(Se3::identity()),
            Some(o) => {
                let xyz = self.reals(o, owner, "xyz", [0.0; 3])?;
                let rpy = self.reals(o, owner, "rpy", [0.0; 3])?;
                Ok(Se3::from_xyz_rpy(Vec3::from(xyz), Vec3::from(rpy)))
            }
        }
    }

    fn link(&self, node: Node<'a, 'input>) -> Result<LinkSpec> {
        let name = self.name_of(node, "<link>")?;
        let owner = format!("link '{}'", clip(name));
        let inertial = match first_child(node, "inertial") {
            None => None,
            Some(inertial) => {
                let owner = format!("{owner} <inertial>");
                let origin = self.origin(inertial, &owner)?;
                let missing = |tag: &str| self.err(inertial, &owner, format!("has no <{tag}>"));
                let mass_node = first_child(inertial, "mass").ok_or_else(|| missing("mass"))?;
                let mass = self.required_real(mass_node, &owner, "value")?;
                let i = first_child(inertial, "inertia").ok_or_else(|| missing("inertia"))?;
                let mut v = [0.0; 6];
                for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
                    v[k] = self.required_real(i, &owner, attr)?;
                }
                let [ixx, ixy, ixz, iyy, iyz, izz] = v;
                let inertia = Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
                Some(InertialSpec { mass, origin, inertia })
            }
        };
        // visual/geometry/mesh filenames (other geometry and collision elements are not needed)
        let meshes = node
            .children()
            .filter(|n| n.is_element() && n.tag_name().name() == "visual")
            .filter_map(|v| first_child(v, "geometry"))
            .filter_map(|g| first_child(g, "mesh"))
            .filter_map(|m| m.attribute("filename"))
            .map(String::from)
            .collect();
        Ok(LinkSpec { name: name.into(), inertial, meshes })
    }

    fn joint(&self, node: Node<'a, 'input>) -> Result<JointSpec> {
        let name = self.name_of(node, "<joint>")?;
        let owner = format!("joint '{}'", clip(name));
        let kind = match node.attribute("type") {
            None => return Err(self.err(node, &owner, "has no type attribute".into())),
            Some("revolute") => JointType::Revolute,
            Some("continuous") => JointType::Continuous,
            Some("prismatic") => JointType::Prismatic,
            Some("fixed") => JointType::Fixed,
            Some("floating") => JointType::Floating,
            Some("planar") => JointType::Planar,
            Some(other) => {
                return Err(self.err(
                    node,
                    &owner,
                    format!(
                        "unknown joint type '{}' (expected revolute, continuous, prismatic, fixed, floating or planar)",
                        clip(other)
                    ),
                ))
            }
        };
        let link_of = |tag: &str| -> Result<&'a str> {
            let el = first_child(node, tag).ok_or_else(|| self.err(node, &owner, format!("has no <{tag}>")))?;
            match el.attribute("link") {
                Some(l) if !l.is_empty() => Ok(l),
                _ => Err(self.err(el, &format!("{owner} <{tag}>"), "has no link attribute".into())),
            }
        };
        let parent = link_of("parent")?;
        let child = link_of("child")?;
        let mut j = JointSpec::new(name, kind, parent, child, self.origin(node, &owner)?);
        j.axis = Vec3::from(match first_child(node, "axis") {
            Some(a) => self.reals(a, &owner, "xyz", [1.0, 0.0, 0.0])?,
            None => [1.0, 0.0, 0.0],
        });
        // <limit>: position limits for revolute and prismatic joints (required), effort and velocity
        match first_child(node, "limit") {
            Some(l) => {
                let lower = self.real(l, &owner, "lower", 0.0)?;
                let upper = self.real(l, &owner, "upper", 0.0)?;
                j.effort = self.real(l, &owner, "effort", Real::INFINITY)?;
                j.velocity = self.real(l, &owner, "velocity", Real::INFINITY)?;
                if matches!(kind, JointType::Revolute | JointType::Prismatic) {
                    j.lower = lower;
                    j.upper = upper;
                }
            }
            None if matches!(kind, JointType::Revolute | JointType::Prismatic) => {
                let kind_name = if kind == JointType::Revolute { "revolute" } else { "prismatic" };
                return Err(self.err(node, &owner, format!("is {kind_name} but has no <limit> (URDF requires one)")));
            }
            None => {}
        }
        if let Some(m) = first_child(node, "mimic") {
            let master = match m.attribute("joint") {
                Some(s) if !s.is_empty() => s,
                _ => return Err(self.err(m, &format!("{owner} <mimic>"), "has no joint attribute".into())),
            };
            let multiplier = self.real(m, &owner, "multiplier", 1.0)?;
            let offset = self.real(m, &owner, "offset", 0.0)?;
            j.mimic = Some((master.into(), multiplier, offset));
        }
        if let Some(d) = first_child(node, "dynamics") {
            j.damping = self.real(d, &owner, "damping", 0.0)?;
            j.friction = self.real(d, &owner, "friction", 0.0)?;
        }
        Ok(j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(parse_reals::<3>(" 1 -2.5e-1\t+.5 "), Ok([1.0, -0.25, 0.5]));
        assert_eq!(parse_reals::<1>("3."), Ok([3.0]));
        for bad in ["", "1 2", "1 2 3 4", "a b c", "1 nan 2", "inf 0 0", "1e400 0 0", "1,2,3", "0x1 0 0"] {
            assert!(parse_reals::<3>(bad).is_err(), "{bad}");
        }
        let long = "x".repeat(10_000);
        assert!(parse_reals::<1>(&long).unwrap_err().len() < 100);
    }
}
