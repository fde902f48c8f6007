//! What the integration tests share: the shared test models (the same file as the unit
//! tests' `test_util`), as input files, and options at a resolution.
// Each test binary uses some of these.
#![allow(dead_code, unused_imports)]

#[path = "../../src/test_util.rs"]
mod test_util;

pub use test_util::{model_bytes, model_path, MODELS};

use popup::{InputFile, Options};

/// An input file of `bytes` called `name`.
pub fn file(name: &str, bytes: Vec<u8>) -> InputFile {
    InputFile { name: name.into(), bytes }
}

/// The shared test model `name` as an input file.
pub fn shared(name: &str) -> InputFile {
    file(name, model_bytes(name))
}

/// The default options at resolution `n`.
pub fn opts(n: u32) -> Options {
    Options { resolution: n, ..Options::default() }
}

/// A FOLD file's folded form, read as a reader of the format would: its vertices' 3D
/// coordinates, its faces' vertex lists, and its `popup:modelToFolded` matrix as a map of
/// model points into that frame.
pub struct Folded {
    pub coords: Vec<Vec<f64>>,
    pub faces: Vec<Vec<usize>>,
    matrix: Vec<Vec<f64>>,
}

impl Folded {
    pub fn read(fold: &str) -> Folded {
        let j: serde_json::Value = serde_json::from_str(fold).expect("FOLD is JSON");
        let nums = |v: &serde_json::Value| -> Vec<f64> {
            v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
        };
        let coords =
            j["file_frames"][0]["vertices_coords"].as_array().unwrap().iter().map(nums).collect();
        let matrix = j["popup:modelToFolded"].as_array().unwrap().iter().map(nums).collect();
        let faces = j["faces_vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect())
            .collect();
        Folded { coords, faces, matrix }
    }
    /// Model point `p` in the folded form's frame.
    pub fn map(&self, p: [f64; 3]) -> Vec<f64> {
        let m = &self.matrix;
        (0..3).map(|r| (0..3).map(|c| m[r][c] * p[c]).sum::<f64>() + m[r][3]).collect()
    }
    /// Face `f`'s vertices' coordinates.
    pub fn face(&self, f: &[usize]) -> Vec<&Vec<f64>> {
        f.iter().map(|&v| &self.coords[v]).collect()
    }
}

/// A layout's cut polylines and fold lines, mm.
#[cfg(not(target_arch = "wasm32"))]
pub type SvgLines = (Vec<Vec<[f64; 2]>>, Vec<[[f64; 2]; 2]>);

/// An SVG layout's cut polylines (layer `cut`) and fold lines (layers `mountain`, `valley`),
/// mm, read by roxmltree (a native-only test dependency).
#[cfg(not(target_arch = "wasm32"))]
pub fn read_svg_lines(text: &str) -> SvgLines {
    let doc = roxmltree::Document::parse(text).expect("well-formed");
    let mut cuts = Vec::new();
    let mut folds = Vec::new();
    for g in doc.descendants().filter(|n| n.has_tag_name("g")) {
        match g.attribute("id") {
            Some("cut") => {
                for n in g.children().filter(|n| n.has_tag_name("polyline")) {
                    cuts.push(points(n.attribute("points").unwrap()));
                }
            }
            Some("mountain" | "valley") => {
                for n in g.children().filter(|n| n.has_tag_name("line")) {
                    let a = |k: &str| n.attribute(k).unwrap().parse::<f64>().unwrap();
                    folds.push([[a("x1"), a("y1")], [a("x2"), a("y2")]]);
                }
            }
            _ => {}
        }
    }
    (cuts, folds)
}

/// An SVG `points` attribute's points.
pub fn points(text: &str) -> Vec<[f64; 2]> {
    let v: Vec<f64> = text.split([' ', ',']).map(|t| t.parse().unwrap()).collect();
    v.chunks(2).map(|c| [c[0], c[1]]).collect()
}
