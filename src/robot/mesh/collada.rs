//! COLLADA (.dae) triangles: the positions and the triangle, polygon, fan and strip
//! primitives of every geometry the scene instances, placed by the node transforms above
//! each instance and scaled by `<asset><unit meter>`.
//!
//! Bounds first: the text passes [`crate::robot::xml_scan`] (nesting, element and
//! attribute counts) before roxmltree parses it (no DTD, a node limit); no `count`,
//! `stride` or `offset` a file states is ever used to size an allocation — arrays are
//! read as token streams, keeping only the positions an accessor selects (at most
//! [`super::MAX_MESH_POSITIONS`]) and the corners of the `VERTEX` input, each checked
//! against what was actually read. Node instancing is walked with an explicit stack,
//! at most [`MAX_XML_DEPTH`] deep and [`MAX_XML_ELEMENTS`] visits in all.
//!
//! What is read: `<triangles>`, `<polylist>`, `<polygons>` (a `<ph>`'s outer boundary),
//! `<trifans>`, `<tristrips>`; `<matrix>`, `<translate>`, `<rotate>`, `<scale>`,
//! `<lookat>`; `<instance_geometry>` and `<instance_node>` under the visual scene that
//! `<scene>` instances (every visual scene when it names none; every geometry,
//! untransformed, when no node instances one). Not read: lines, materials, normals,
//! texture coordinates, `<up_axis>` (the file's axes are taken as the link's),
//! `<instance_controller>` (skinned meshes). A `<skew>` is refused.

use super::{Builder, MAX_MESH_POSITIONS, MAX_MESH_TRIANGLES, MeshError, MeshPlace};
use crate::robot::xml_scan::{self, MAX_XML_DEPTH, MAX_XML_ELEMENTS, XmlLimit};
use nalgebra::{Matrix4, Point3, Rotation3, Unit, Vector3};
use roxmltree::{Document, Node, ParsingOptions};
use std::collections::HashMap;

const FORMAT: &str = "COLLADA";

/// Most nodes roxmltree may build: elements (at most [`MAX_XML_ELEMENTS`]) and the
/// text, comments and processing instructions between them.
const MAX_NODES: u32 = 4 * MAX_XML_ELEMENTS as u32;

/// Largest `<input offset>`: the index stride of a primitive is its largest offset + 1.
const MAX_OFFSET: u64 = 255;

/// Largest accessor `stride` (values per element).
const MAX_STRIDE: u64 = 1024;

type Problem = (MeshPlace, String);

pub(super) fn read(bytes: &[u8]) -> Result<Builder, MeshError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return Err(malformed(
            MeshPlace::File,
            "the file is UTF-16 text; expected UTF-8 (convert it, e.g. with iconv)",
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        malformed(
            MeshPlace::Line(line_of(&bytes[..e.valid_up_to()])),
            "not UTF-8 text",
        )
    })?;
    if let Err(limit) = xml_scan::check(text) {
        let (line, what, max) = limit.parts();
        let what = match limit {
            XmlLimit::Depth { .. } => what.to_string(),
            _ => format!("XML {what}"),
        };
        return Err(MeshError::TooMany {
            what,
            at: MeshPlace::Line(line),
            count: max as u64 + 1,
            max: max as u64,
        });
    }
    let options = ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_NODES,
    };
    let doc = Document::parse_with_options(text, options).map_err(|e| {
        if matches!(e, roxmltree::Error::NodesLimitReached) {
            MeshError::TooMany {
                what: "XML nodes (elements, text and comments)".into(),
                at: MeshPlace::File,
                count: MAX_NODES as u64 + 1,
                max: MAX_NODES as u64,
            }
        } else {
            let pos = e.pos();
            malformed(
                MeshPlace::Line(pos.row as usize),
                &format!("not well-formed XML: {e}"),
            )
        }
    })?;
    Scene::new(&doc)?.build().map_err(|e| match e {
        Fail::Mesh(m) => m,
        Fail::Problem((at, problem)) => malformed(at, &problem),
    })
}

fn malformed(at: MeshPlace, problem: &str) -> MeshError {
    MeshError::Malformed {
        format: FORMAT,
        at,
        problem: problem.into(),
    }
}

fn line_of(before: &[u8]) -> usize {
    1 + before.iter().filter(|&&c| c == b'\n').count()
}

/// A problem found while building: a budget error as it is, or a place and a message.
enum Fail {
    Mesh(MeshError),
    Problem(Problem),
}

impl From<MeshError> for Fail {
    fn from(e: MeshError) -> Self {
        Fail::Mesh(e)
    }
}

impl From<Problem> for Fail {
    fn from(p: Problem) -> Self {
        Fail::Problem(p)
    }
}

/// A geometry's triangles, read once however often it is instanced.
struct Part {
    positions: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

struct Scene<'a, 'i> {
    doc: &'a Document<'i>,
    /// `<geometry>` elements by id, in file order.
    geometries: Vec<(&'a str, Node<'a, 'i>)>,
    /// Every element with an id (for `#id` references).
    by_id: HashMap<&'a str, Node<'a, 'i>>,
    /// `<asset><unit meter>`.
    unit: f64,
}

impl<'a, 'i> Scene<'a, 'i> {
    fn new(doc: &'a Document<'i>) -> Result<Self, MeshError> {
        let root = doc.root_element();
        if root.tag_name().name() != "COLLADA" {
            return Err(malformed(
                MeshPlace::Line(doc.text_pos_at(root.range().start).row as usize),
                &format!(
                    "the root element is <{}>; expected <COLLADA>",
                    root.tag_name().name()
                ),
            ));
        }
        let mut by_id = HashMap::new();
        let mut geometries = Vec::new();
        for n in root.descendants().filter(Node::is_element) {
            if let Some(id) = n.attribute("id") {
                by_id.insert(id, n);
                if n.tag_name().name() == "geometry" {
                    geometries.push((id, n));
                }
            }
        }
        let mut scene = Scene {
            doc,
            geometries,
            by_id,
            unit: 1.0,
        };
        if let Some(unit) = child(root, "asset").and_then(|a| child(a, "unit")) {
            let at = scene.at(unit);
            let meter = unit.attribute("meter").unwrap_or("1");
            scene.unit = number(meter)
                .filter(|m| m.is_finite() && *m > 0.0)
                .ok_or_else(|| {
                    malformed(
                        at,
                        &format!("<unit meter=\"{meter}\">: expected a finite number > 0"),
                    )
                })?;
        }
        Ok(scene)
    }

    fn at(&self, n: Node) -> MeshPlace {
        MeshPlace::Line(self.doc.text_pos_at(n.range().start).row as usize)
    }

    /// Refuses `more` items on top of `have` beyond `max`, naming `n`'s line (looked up
    /// only then: finding a line is linear in the file).
    fn room(&self, what: &str, have: usize, more: usize, max: usize, n: Node) -> Result<(), Fail> {
        if have as u64 + more as u64 > max as u64 {
            Builder::room(what, have, more as u64, max, self.at(n))?;
        }
        Ok(())
    }

    fn problem(&self, n: Node, message: String) -> Fail {
        Fail::Problem((self.at(n), message))
    }

    /// The element `#id` names.
    fn target(&self, from: Node<'a, 'i>, attr: &str) -> Result<Node<'a, 'i>, Fail> {
        let url = from.attribute(attr).unwrap_or("");
        let id = url.strip_prefix('#').ok_or_else(|| {
            self.problem(
                from,
                format!(
                    "<{} {attr}=\"{url}\">: expected a reference '#ID' within the file",
                    from.tag_name().name()
                ),
            )
        })?;
        self.by_id.get(id).copied().ok_or_else(|| {
            self.problem(
                from,
                format!(
                    "<{} {attr}=\"{url}\">: no element has id '{id}'",
                    from.tag_name().name()
                ),
            )
        })
    }

    fn build(&self) -> Result<Builder, Fail> {
        let instances = self.instances()?;
        let mut parts: HashMap<&str, Part> = HashMap::new();
        let mut out = Builder::default();
        let unit = Matrix4::new_scaling(self.unit);
        let all: Vec<(Node<'a, 'i>, Matrix4<f64>)> = if instances.is_empty() {
            self.geometries.iter().map(|(_, g)| (*g, unit)).collect()
        } else {
            instances.into_iter().map(|(g, m)| (g, unit * m)).collect()
        };
        for (geometry, m) in all {
            let id = geometry.attribute("id").unwrap_or("");
            if !parts.contains_key(id) {
                let part = self.part(geometry)?;
                parts.insert(id, part);
            }
            let part = &parts[id];
            let (nv, nt) = (part.positions.len(), part.triangles.len());
            self.room(
                "positions",
                out.vertices.len(),
                nv,
                MAX_MESH_POSITIONS,
                geometry,
            )?;
            self.room(
                "triangles",
                out.triangles.len(),
                nt,
                MAX_MESH_TRIANGLES,
                geometry,
            )?;
            let base = out.vertices.len() as u32;
            out.vertices
                .extend(part.positions.iter().map(|p| m.transform_point(p)));
            out.triangles.extend(
                part.triangles
                    .iter()
                    .map(|t| [base + t[0], base + t[1], base + t[2]]),
            );
        }
        Ok(out)
    }

    /// The geometries the scene instances, each with the transform above it.
    fn instances(&self) -> Result<Vec<(Node<'a, 'i>, Matrix4<f64>)>, Fail> {
        let root = self.doc.root_element();
        let scenes: Vec<Node> =
            match child(root, "scene").and_then(|s| child(s, "instance_visual_scene")) {
                Some(inst) => vec![self.target(inst, "url")?],
                None => child(root, "library_visual_scenes")
                    .map(|l| children(l, "visual_scene").collect())
                    .unwrap_or_default(),
            };
        let mut out = Vec::new();
        // (node, transform above it, instancing depth)
        let mut stack: Vec<(Node, Matrix4<f64>, usize)> = Vec::new();
        for s in scenes {
            stack.extend(
                children(s, "node")
                    .collect::<Vec<_>>()
                    .into_iter()
                    .rev()
                    .map(|n| (n, Matrix4::identity(), 0)),
            );
        }
        let mut visits = 0usize;
        while let Some((node, above, depth)) = stack.pop() {
            visits += 1;
            if visits > MAX_XML_ELEMENTS {
                return Err(MeshError::TooMany {
                    what: "node visits (nodes instanced through <instance_node>)".into(),
                    at: self.at(node),
                    count: visits as u64,
                    max: MAX_XML_ELEMENTS as u64,
                }
                .into());
            }
            if depth > MAX_XML_DEPTH {
                return Err(MeshError::TooMany {
                    what: "levels of <instance_node> (a node that instances itself?)".into(),
                    at: self.at(node),
                    count: depth as u64,
                    max: MAX_XML_DEPTH as u64,
                }
                .into());
            }
            let here = above * self.transform(node)?;
            let mut next = Vec::new();
            for c in node.children().filter(Node::is_element) {
                match c.tag_name().name() {
                    "instance_geometry" => {
                        let g = self.target(c, "url")?;
                        if g.tag_name().name() != "geometry" {
                            return Err(self.problem(
                                c,
                                format!(
                                    "<instance_geometry> refers to a <{}>; expected a <geometry>",
                                    g.tag_name().name()
                                ),
                            ));
                        }
                        out.push((g, here));
                    }
                    "node" => next.push((c, here, depth + 1)),
                    "instance_node" => {
                        let n = self.target(c, "url")?;
                        if n.tag_name().name() != "node" {
                            return Err(self.problem(
                                c,
                                format!(
                                    "<instance_node> refers to a <{}>; expected a <node>",
                                    n.tag_name().name()
                                ),
                            ));
                        }
                        next.push((n, here, depth + 1));
                    }
                    _ => {}
                }
            }
            stack.extend(next.into_iter().rev());
        }
        Ok(out)
    }

    /// A node's own transform: its transform elements composed in order.
    fn transform(&self, node: Node) -> Result<Matrix4<f64>, Fail> {
        let mut m = Matrix4::identity();
        for c in node.children().filter(Node::is_element) {
            let name = c.tag_name().name();
            let want = match name {
                "matrix" => 16,
                "translate" | "scale" => 3,
                "rotate" => 4,
                "lookat" => 9,
                "skew" => {
                    return Err(self.problem(
                        c,
                        "a <skew> transform; not supported (bake it into the vertices)".into(),
                    ));
                }
                _ => continue,
            };
            let v = self.fixed_numbers(c, want)?;
            let t = match name {
                "matrix" => Matrix4::from_row_slice(&v),
                "translate" => Matrix4::new_translation(&Vector3::new(v[0], v[1], v[2])),
                "scale" => Matrix4::new_nonuniform_scaling(&Vector3::new(v[0], v[1], v[2])),
                "rotate" => {
                    let axis = Vector3::new(v[0], v[1], v[2]);
                    match Unit::try_new(axis, 1e-12) {
                        Some(axis) => {
                            Rotation3::from_axis_angle(&axis, v[3].to_radians()).to_homogeneous()
                        }
                        None => Matrix4::identity(), // a zero axis turns nothing
                    }
                }
                _ => {
                    // lookat: eye, target, up
                    let eye = Point3::new(v[0], v[1], v[2]);
                    let target = Point3::new(v[3], v[4], v[5]);
                    let up = Vector3::new(v[6], v[7], v[8]);
                    let view = Matrix4::look_at_rh(&eye, &target, &up);
                    view.try_inverse().ok_or_else(|| {
                        self.problem(
                            c,
                            "a <lookat> whose eye, target and up span no frame".into(),
                        )
                    })?
                }
            };
            m *= t;
        }
        Ok(m)
    }

    /// Exactly `want` numbers in `n`'s text.
    fn fixed_numbers(&self, n: Node, want: usize) -> Result<Vec<f64>, Fail> {
        let mut v = Vec::with_capacity(want);
        for w in n.text().unwrap_or("").split_ascii_whitespace() {
            if v.len() == want {
                return Err(self.problem(
                    n,
                    format!("<{}>: more than {want} numbers", n.tag_name().name()),
                ));
            }
            v.push(number(w).ok_or_else(|| {
                self.problem(
                    n,
                    format!("<{}>: '{w}' is not a number", n.tag_name().name()),
                )
            })?);
        }
        if v.len() != want {
            return Err(self.problem(
                n,
                format!(
                    "<{}>: {} numbers; expected {want}",
                    n.tag_name().name(),
                    v.len()
                ),
            ));
        }
        Ok(v)
    }

    /// A `<geometry>`'s positions and triangles.
    fn part(&self, geometry: Node<'a, 'i>) -> Result<Part, Fail> {
        let Some(mesh) = child(geometry, "mesh") else {
            // <convex_mesh>, <spline>, <brep>: no triangles here
            return Ok(Part {
                positions: Vec::new(),
                triangles: Vec::new(),
            });
        };
        let vertices = child(mesh, "vertices")
            .ok_or_else(|| self.problem(mesh, "a <mesh> without <vertices>".into()))?;
        let position = children(vertices, "input")
            .find(|i| i.attribute("semantic") == Some("POSITION"))
            .ok_or_else(|| {
                self.problem(
                    vertices,
                    "<vertices> without an <input semantic=\"POSITION\">".into(),
                )
            })?;
        let source = self.target(position, "source")?;
        let positions = self.positions(source)?;
        let mut part = Part {
            positions,
            triangles: Vec::new(),
        };
        let vertices_id = vertices.attribute("id").unwrap_or("");
        for prim in mesh.children().filter(Node::is_element) {
            let kind = prim.tag_name().name();
            if matches!(
                kind,
                "triangles" | "polylist" | "polygons" | "trifans" | "tristrips"
            ) {
                self.primitive(prim, vertices_id, &mut part)?;
            }
        }
        Ok(part)
    }

    /// The points of a `<source>`: its accessor's first three values of each element.
    fn positions(&self, source: Node) -> Result<Vec<Point3<f64>>, Fail> {
        if source.tag_name().name() != "source" {
            return Err(self.problem(
                source,
                format!(
                    "a POSITION input refers to a <{}>; expected a <source>",
                    source.tag_name().name()
                ),
            ));
        }
        let accessor = child(source, "technique_common")
            .and_then(|t| child(t, "accessor"))
            .ok_or_else(|| {
                self.problem(
                    source,
                    "a <source> without <technique_common><accessor>".into(),
                )
            })?;
        let array = self.target(accessor, "source")?;
        let array_kind = array.tag_name().name();
        if array_kind != "float_array" {
            return Err(self.problem(
                array,
                format!("the positions are a <{array_kind}>; expected a <float_array>"),
            ));
        }
        let count = self.whole(accessor, "count", None)?;
        let stride = self.whole(accessor, "stride", Some(1))?;
        let offset = self.whole(accessor, "offset", Some(0))?;
        if !(3..=MAX_STRIDE).contains(&stride) {
            return Err(self.problem(
                accessor,
                format!(
                    "<accessor stride=\"{stride}\">: positions need 3 to {MAX_STRIDE} values each"
                ),
            ));
        }
        self.room(
            "positions",
            0,
            count.min(usize::MAX as u64) as usize,
            MAX_MESH_POSITIONS,
            accessor,
        )?;
        // the accessor's last value, checked against what the array holds once read
        let last = (count.max(1) - 1)
            .checked_mul(stride)
            .and_then(|v| v.checked_add(offset))
            .and_then(|v| v.checked_add(2))
            .ok_or_else(|| {
                self.problem(
                    accessor,
                    format!("<accessor count=\"{count}\" stride=\"{stride}\" offset=\"{offset}\">: its values lie past any array"),
                )
            })?;
        let mut points = Vec::with_capacity(count as usize);
        let mut xyz = [0.0; 3];
        let mut read = 0u64;
        for w in array.text().unwrap_or("").split_ascii_whitespace() {
            let k = read;
            read += 1;
            if count == 0 || k < offset || k > last {
                continue;
            }
            let within = (k - offset) % stride;
            if within < 3 {
                xyz[within as usize] = number(w).ok_or_else(|| {
                    self.problem(
                        array,
                        format!("<float_array>: value {k} '{w}' is not a number"),
                    )
                })?;
                if within == 2 {
                    points.push(Point3::new(xyz[0], xyz[1], xyz[2]));
                }
            }
        }
        if let Some(stated) = array.attribute("count")
            && stated.parse::<u64>().ok() != Some(read)
        {
            return Err(self.problem(
                array,
                format!("<float_array count=\"{stated}\"> holds {read} values"),
            ));
        }
        if count > 0 && read <= last {
            return Err(self.problem(
                accessor,
                format!(
                    "<accessor count=\"{count}\" stride=\"{stride}\" offset=\"{offset}\"> needs {} values; the array holds {read}",
                    last + 1
                ),
            ));
        }
        Ok(points)
    }

    /// A whole-number attribute (≥ 0), or `default` when absent.
    fn whole(&self, n: Node, attr: &str, default: Option<u64>) -> Result<u64, Fail> {
        match (n.attribute(attr), default) {
            (None, Some(d)) => Ok(d),
            (None, None) => {
                Err(self.problem(n, format!("<{}> without its {attr}", n.tag_name().name())))
            }
            (Some(v), _) => v.trim().parse::<u64>().map_err(|_| {
                self.problem(
                    n,
                    format!(
                        "<{} {attr}=\"{v}\">: expected a whole number ≥ 0",
                        n.tag_name().name()
                    ),
                )
            }),
        }
    }

    /// The triangles of one primitive element, into `part`.
    fn primitive(&self, prim: Node, vertices_id: &str, part: &mut Part) -> Result<(), Fail> {
        let kind = prim.tag_name().name();
        let mut stride = 0u64;
        let mut vertex_offset = None;
        for input in children(prim, "input") {
            let offset = self.whole(input, "offset", None)?;
            if offset > MAX_OFFSET {
                return Err(MeshError::TooMany {
                    what: format!("<{kind}> <input offset>"),
                    at: self.at(input),
                    count: offset,
                    max: MAX_OFFSET,
                }
                .into());
            }
            stride = stride.max(offset + 1);
            if input.attribute("semantic") == Some("VERTEX") {
                let src = input.attribute("source").unwrap_or("");
                if src.strip_prefix('#') != Some(vertices_id) {
                    return Err(self.problem(
                        input,
                        format!("<input semantic=\"VERTEX\" source=\"{src}\">: expected the mesh's <vertices> '#{vertices_id}'"),
                    ));
                }
                vertex_offset = Some(offset);
            }
        }
        let Some(vertex_offset) = vertex_offset else {
            return Ok(()); // no positions: nothing to collide with
        };
        let count = self.whole(prim, "count", None)?;
        let n = part.positions.len() as u64;
        // The corners of one <p>: every stride-th index from the VERTEX offset, checked.
        let corners = |p: Node, out: &mut Vec<u32>| -> Result<u64, Fail> {
            out.clear();
            let mut read = 0u64;
            for w in p.text().unwrap_or("").split_ascii_whitespace() {
                let k = read;
                read += 1;
                if k % stride != vertex_offset {
                    continue;
                }
                let i: u64 = w
                    .parse()
                    .map_err(|_| self.problem(p, format!("<p>: '{w}' is not an index ≥ 0")))?;
                if i >= n {
                    return Err(
                        self.problem(p, format!("<p>: vertex index {i}; the positions hold {n}"))
                    );
                }
                out.push(i as u32);
                self.room(
                    "corners of one primitive",
                    out.len(),
                    0,
                    3 * MAX_MESH_TRIANGLES,
                    p,
                )?;
            }
            if !read.is_multiple_of(stride) {
                return Err(self.problem(
                    p,
                    format!("<p>: {read} indices, not a multiple of the {stride} inputs' stride"),
                ));
            }
            Ok(read / stride)
        };
        let mut c = Vec::new();
        let tri = |part: &mut Part, t: [u32; 3]| -> Result<(), Fail> {
            self.room(
                "triangles",
                part.triangles.len(),
                1,
                MAX_MESH_TRIANGLES,
                prim,
            )?;
            part.triangles.push(t);
            Ok(())
        };
        match kind {
            "triangles" | "polylist" => {
                let Some(p) = child(prim, "p") else {
                    return Ok(());
                };
                let got = corners(p, &mut c)?;
                let sizes: Vec<u64> = if kind == "triangles" {
                    if got != 3 * count {
                        return Err(self.problem(
                            p,
                            format!("<triangles count=\"{count}\"> needs {} vertices in <p>; it has {got}", 3 * count),
                        ));
                    }
                    Vec::new()
                } else {
                    let vcount = child(prim, "vcount")
                        .ok_or_else(|| self.problem(prim, "<polylist> without <vcount>".into()))?;
                    let mut sizes = Vec::new();
                    let mut sum = 0u64;
                    for w in vcount.text().unwrap_or("").split_ascii_whitespace() {
                        let s: u64 = w.parse().map_err(|_| {
                            self.problem(vcount, format!("<vcount>: '{w}' is not a whole number"))
                        })?;
                        sum += s;
                        if sum > got {
                            return Err(self.problem(
                                vcount,
                                format!("<vcount> adds up to more than the {got} vertices in <p>"),
                            ));
                        }
                        sizes.push(s);
                    }
                    if sizes.len() as u64 != count || sum != got {
                        return Err(self.problem(
                            vcount,
                            format!(
                                "<polylist count=\"{count}\">: <vcount> has {} polygons of {sum} vertices; <p> has {got}",
                                sizes.len()
                            ),
                        ));
                    }
                    sizes
                };
                if kind == "triangles" {
                    for t in c.chunks_exact(3) {
                        tri(part, [t[0], t[1], t[2]])?;
                    }
                } else {
                    let mut start = 0usize;
                    for s in sizes {
                        let poly = &c[start..start + s as usize];
                        start += s as usize;
                        for j in 1..poly.len().saturating_sub(1) {
                            tri(part, [poly[0], poly[j], poly[j + 1]])?;
                        }
                    }
                }
            }
            _ => {
                // polygons, trifans, tristrips: one <p> per polygon, fan or strip
                let mut found = 0u64;
                for p in prim.children().filter(Node::is_element) {
                    let p = match p.tag_name().name() {
                        "p" => p,
                        "ph" if kind == "polygons" => match child(p, "p") {
                            Some(outer) => outer,
                            None => continue,
                        },
                        _ => continue,
                    };
                    found += 1;
                    corners(p, &mut c)?;
                    for j in 1..c.len().saturating_sub(1) {
                        let t = if kind == "tristrips" {
                            let (a, b) = (c[j - 1], c[j]);
                            if j % 2 == 1 {
                                [a, b, c[j + 1]]
                            } else {
                                [b, a, c[j + 1]]
                            }
                        } else {
                            [c[0], c[j], c[j + 1]]
                        };
                        tri(part, t)?;
                    }
                }
                if found != count {
                    return Err(self.problem(
                        prim,
                        format!("<{kind} count=\"{count}\"> holds {found} <p> elements"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The first child element named `name`.
fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// The child elements named `name`.
fn children<'a, 'i: 'a>(n: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// A number as COLLADA writers write it (some write a decimal comma).
fn number(w: &str) -> Option<f64> {
    w.parse::<f64>().ok().or_else(|| {
        w.contains(',')
            .then(|| w.replace(',', ".").parse().ok())
            .flatten()
    })
}
