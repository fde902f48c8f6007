//! The separate files of a card in one zip archive (DESIGN §6), for the page's download: the
//! cut, score and print parts as cutter-style SVG and the cut and score parts as DXF, written
//! with the `zip` crate (deflate).

use super::{dxf, svg_part, Part, Perforation};
use crate::colour::ColourImage;
use crate::layout::Layout;
use crate::options::{MessageMode, SvgStyle};
use std::io::Write;

/// A file name from the card's title: letters, digits, `-`, `_`, `.` and spaces kept, the
/// rest `_`, no leading dot; "card" when nothing is left.
pub fn file_stem(title: &str) -> String {
    let s: String = title
        .chars()
        .map(|c| if c.is_alphanumeric() || "-_. ".contains(c) { c } else { '_' })
        .collect();
    let s = s.trim().trim_start_matches('.').to_string();
    if s.is_empty() {
        "card".into()
    } else {
        s
    }
}

/// The names and contents of the separate files: `STEM-cut.svg`, `STEM-score.svg`,
/// `STEM-print.svg` (with colours or a printed message only), `STEM-cut.dxf`, `STEM-score.dxf`.
pub fn separate_files(
    layout: &Layout,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
) -> Vec<(String, String)> {
    let stem = file_stem(title);
    let mut files = Vec::new();
    for (part, suffix) in Part::SEPARATE {
        let printed = layout.message.as_ref().is_some_and(|m| m.mode == MessageMode::Print);
        if part == Part::Print && colours.is_none() && !printed {
            continue;
        }
        let svg = svg_part(layout, SvgStyle::Cutter, title, colours, perforation, part);
        files.push((format!("{stem}-{suffix}.svg"), svg));
    }
    for (part, suffix) in Part::SEPARATE {
        if part != Part::Print {
            files.push((format!("{stem}-{suffix}.dxf"), dxf(layout, perforation, part)));
        }
    }
    files
}

/// [`separate_files`] as a zip archive, every file deflated.
pub fn separate_zip(
    layout: &Layout,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1));
    for (name, text) in separate_files(layout, title, colours, perforation) {
        // Writing into memory fails only on a name the archive refuses; the names are ours.
        if zip.start_file(name, opts).is_ok() {
            let _ = zip.write_all(text.as_bytes());
        }
    }
    zip.finish().map(|c| c.into_inner()).unwrap_or_default()
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::export::test_layouts::*;
    use std::io::Read;

    #[test]
    fn the_zip_holds_the_separate_files_as_written() {
        for (name, l) in cards() {
            let p = Perforation::CARD;
            let bytes = separate_zip(&l, "a/b: house", None, Some(&p));
            let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).unwrap();
            let want = separate_files(&l, "a/b: house", None, Some(&p));
            assert_eq!(z.len(), want.len(), "{name}");
            let names: Vec<&str> = want.iter().map(|(n, _)| n.as_str()).collect();
            assert_eq!(
                names,
                [
                    "a_b_ house-cut.svg",
                    "a_b_ house-score.svg",
                    "a_b_ house-cut.dxf",
                    "a_b_ house-score.dxf"
                ]
            );
            for (k, (n, text)) in want.iter().enumerate() {
                let mut f = z.by_index(k).unwrap();
                assert_eq!(f.name().unwrap(), n.as_str());
                assert_eq!(f.compression(), zip::CompressionMethod::Deflated);
                let mut got = String::new();
                f.read_to_string(&mut got).unwrap();
                assert_eq!(&got, text, "{name} {n}");
            }
            assert_eq!(
                want[0].1,
                svg_part(&l, SvgStyle::Cutter, "a/b: house", None, Some(&p), Part::Cut)
            );
        }
        assert_eq!(file_stem("..//"), "__");
        assert_eq!(file_stem(" "), "card");
    }
}
