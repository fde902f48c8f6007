//! The command line, end to end: the real binary on a shared model, its sheet option against
//! the SVG it writes, its errors; and the minimum-feature pass measured on the output.
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

mod common;

fn model(name: &str) -> String {
    let p = common::model_path(name);
    assert!(
        std::path::Path::new(&p).exists(),
        "{p} is missing (the test models live in tests/models of the repository)"
    );
    p
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("popup-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn root_size(svg: &str) -> (String, String) {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let root = doc.root_element();
    (root.attribute("width").unwrap().to_string(), root.attribute("height").unwrap().to_string())
}

#[test]
fn writes_svg_and_fold_and_reports_a_verified_card() {
    let (svg, fold) = (tmp("c.svg"), tmp("c.fold"));
    let out = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([&model("building-small-c.glb"), "--resolution", "64", "--svg"])
        .arg(&svg)
        .arg("--fold")
        .arg(&fold)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    for key in ["patches", "folds", "cuts", "fidelity", "verifier    pass", "time (ms)"] {
        assert!(text.contains(key), "missing '{key}' in:\n{text}");
    }
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(root_size(&svg), ("210mm".into(), "297mm".into()), "A4 portrait by default");
    let fold: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fold).unwrap()).unwrap();
    assert_eq!(fold["file_spec"], 1.2);
}

/// `--style simulator` writes the FOLD file for Origami Simulator too: every face a triangle,
/// the placement recorded, the card verified.
#[test]
fn the_simulator_style_writes_a_triangulated_fold() {
    let fold = tmp("sim.fold");
    let out = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([&model("building-small-b.glb"), "--resolution", "64", "--style", "simulator"])
        .arg("--fold")
        .arg(&fold)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("verifier    pass"), "{text}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fold).unwrap()).unwrap();
    assert_eq!(j["file_spec"], 1.2);
    let faces = j["faces_vertices"].as_array().unwrap();
    assert!(faces.len() > 1000 && faces.iter().all(|f| f.as_array().unwrap().len() == 3));
    assert!(j["popup:modelToFolded"].is_array());
}

/// The cut lines on the model's outlines by default, `--grid-cuts` on the grid's (DESIGN
/// §3.5.2): the same folds, other cut lines, both verified; the default prints its
/// `outlines` timing.
#[test]
fn grid_cuts_puts_the_cut_lines_back_on_the_grid() {
    let run = |extra: &[&str]| {
        let svg = tmp(&format!("grid-cuts-{}.svg", extra.len()));
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .args(["sample:temple", "--no-search", "--svg"])
            .arg(&svg)
            .args(extra)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(text.contains("verifier    pass"), "{text}");
        let svg = std::fs::read_to_string(&svg).unwrap();
        let cut = svg.split("id=\"cut\"").nth(1).unwrap().split("</g>").next().unwrap().to_string();
        let folds = text.lines().find(|l| l.starts_with("folds")).unwrap().to_string();
        (text, cut, folds)
    };
    let (on, cut_on, folds_on) = run(&[]);
    let (off, cut_off, folds_off) = run(&["--grid-cuts"]);
    assert!(on.contains("outlines ") && !off.contains("outlines "), "{on}\n{off}");
    assert_eq!(folds_on, folds_off);
    assert_ne!(cut_on, cut_off, "the outlines moved no cut line");
}

/// `--step MM` draws the eaves house's roof as steps (DESIGN §3.3.1): fewer folds than its
/// one-cell stairs, said on the "steps" line; a step out of range is refused by name.
#[test]
fn the_step_option_draws_roofs_as_steps() {
    let run = |step: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .args(["sample:house", "--backdrop", "0.5", "--step", step])
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let folds = |text: &str| -> usize {
        let line = text.lines().find(|l| l.starts_with("folds")).expect("a folds line");
        line.split(|c: char| !c.is_ascii_digit()).filter_map(|w| w.parse::<usize>().ok()).sum()
    };
    let (ok0, plain, e0) = run("0");
    let (ok5, stepped, e5) = run("5");
    assert!(ok0 && ok5, "{e0}{e5}");
    assert!(stepped.contains("verifier    pass") && plain.contains("verifier    pass"));
    assert!(!plain.contains("steps       "), "{plain}");
    assert!(stepped.contains("steps       ") && stepped.contains("cells (5.7 mm)"), "{stepped}");
    assert!(2 * folds(&stepped) <= folds(&plain) + 4, "{stepped}\n{plain}");
    let (ok, _, err) = run("80");
    assert!(!ok && err.contains("step size 80 mm is out of range"), "{err}");
}

#[test]
fn the_sheet_option_sets_the_svg_size() {
    for (sheet, w, h) in [
        ("a5-landscape", "210mm", "148mm"),
        ("letter", "215.9mm", "279.4mm"),
        ("300x200", "300mm", "200mm"),
        ("a4-landscape", "297mm", "210mm"),
    ] {
        let svg = tmp(&format!("{sheet}.svg"));
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .args([
                &model("building-garage.glb"),
                "--resolution",
                "32",
                "--sheet",
                sheet,
                "--style",
                "cutter",
                "--svg",
            ])
            .arg(&svg)
            .output()
            .unwrap();
        assert!(out.status.success(), "{sheet}: {}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(
            root_size(&std::fs::read_to_string(&svg).unwrap()),
            (w.into(), h.into()),
            "--sheet {sheet}"
        );
    }
}

/// The view against the whole model is printed only when the card clips the model: with
/// ground and backdrop at its foot and back the whole model is the one the view was
/// measured against.
#[test]
fn the_whole_models_view_is_given_when_the_ground_clips_it() {
    let line = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .args([&model("building-garage.glb"), "--resolution", "32", "--no-search"])
            .args(extra)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(out.status.success() && text.contains("verifier    pass"), "{text}");
        let after_view = text.lines().skip_while(|l| !l.starts_with("view ")).nth(1);
        after_view.unwrap_or_default().trim().to_string()
    };
    assert_eq!(line(&[]), "the whole model: nothing clipped at ground and backdrop");
    let clipped = line(&["--ground", "0.4"]);
    assert!(
        clipped.starts_with("against the whole model (not clipped at ground and backdrop): "),
        "{clipped}"
    );
}

#[test]
fn errors_exit_non_zero_with_a_message() {
    let bad = tmp("not-a-model.glb");
    std::fs::write(&bad, b"hello").unwrap();
    for args in [
        vec![bad.to_str().unwrap().to_string()],
        vec![model("building-garage.glb"), "--resolution".into(), "8".into()],
        vec!["--sheet".into(), "huge".into(), model("building-garage.glb")],
        vec![],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_popup")).args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("popup: "), "{args:?}: {err}");
    }
}

/// `--dxf`, `--perforate` and `--separate`: the files are written, the DXF read back by the
/// `dxf` crate, the separate files hold the whole between them; bad values are errors.
#[test]
fn writes_dxf_perforations_and_separate_files() {
    let (svg, dxf) = (tmp("m.svg"), tmp("m.dxf"));
    let out = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([&model("building-small-b.glb"), "--resolution", "64", "--style", "cutter"])
        .args(["--perforate", "2,1", "--separate", "--svg"])
        .arg(&svg)
        .arg("--dxf")
        .arg(&dxf)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("verifier    pass"), "{text}");
    let read = |name: &str| {
        let t = std::fs::read_to_string(tmp(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let d = dxf::Drawing::load(&mut t.as_bytes()).unwrap();
        let mut layers: Vec<String> = d.entities().map(|e| e.common.layer.clone()).collect();
        layers.dedup();
        (d.entities().count(), layers)
    };
    let (all, layers) = read("m.dxf");
    let (cut, cut_layers) = read("m-cut.dxf");
    let (score, score_layers) = read("m-score.dxf");
    assert_eq!(cut + score, all);
    assert!(cut_layers.iter().all(|l| l == "OUTLINE" || l == "CUT"), "{cut_layers:?}");
    assert!(score_layers.iter().all(|l| l == "MOUNTAIN" || l == "VALLEY"), "{score_layers:?}");
    assert!(layers.contains(&"MOUNTAIN".to_string()) || layers.contains(&"VALLEY".to_string()));
    // The perforations: every fold line of the score file is a dash of 2 mm.
    let t = std::fs::read_to_string(tmp("m-score.dxf")).unwrap();
    let d = dxf::Drawing::load(&mut t.as_bytes()).unwrap();
    for e in d.entities() {
        let dxf::entities::EntityType::Line(l) = &e.specific else { panic!("{e:?}") };
        let len = (l.p2.x - l.p1.x).hypot(l.p2.y - l.p1.y);
        assert!((len - 2.0).abs() < 2e-3, "dash {len}");
    }
    for part in ["m-cut.svg", "m-score.svg"] {
        let t = std::fs::read_to_string(tmp(part)).unwrap();
        roxmltree::Document::parse(&t).expect("well-formed");
    }
    // No colours in this model without its texture: no print file, and it says so.
    assert!(text.contains("no print file"), "{text}");
    for args in [
        vec![model("building-garage.glb"), "--perforate".into(), "2".into()],
        vec![model("building-garage.glb"), "--perforate".into(), "0,1".into()],
        vec![model("building-garage.glb"), "--separate".into()],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_popup")).args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("popup: ") && err.len() > 20, "{args:?}: {err}");
    }
}

/// The minimum feature width, measured on the output: a box with a pillar 0.04 wide in front
/// of it, about 10 mm on the sheet. With a 12 mm minimum every patch but ground and backdrop
/// is at least 12 mm across on the sheet, both ways; with none, the pillar stays.
#[test]
fn no_patch_is_narrower_than_the_minimum_feature_width() {
    use popup::{pipeline::generate_mesh, sample, verify, Options};
    let mesh =
        sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 0.6, 0.4]), ([0.48, 0.0, 0.4], [0.52, 0.5, 0.6])]);
    let narrowest = |min: f64| {
        let o = Options { resolution: 64, min_feature_mm: min, ..Options::default() };
        let c = generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
        assert!(verify::verify(&c.layout).ok);
        let l = &c.layout;
        // Size of a patch: its widest run of faces in one row and its longest in one column,
        // the smaller of the two, in mm.
        let mut worst = f64::INFINITY;
        for (p, patch) in l.patches.iter().enumerate() {
            if p as u32 == l.ground || p as u32 == l.backdrop {
                continue;
            }
            let mut rows: std::collections::BTreeMap<i32, usize> = Default::default();
            let mut cols: std::collections::BTreeMap<u32, usize> = Default::default();
            for &f in &patch.faces {
                let face = &l.faces[f as usize];
                *rows.entry(face.row).or_default() += 1;
                *cols.entry(face.col).or_default() += 1;
            }
            // Patches are convex enough here that a row's faces are one run.
            let wide = *rows.values().max().unwrap_or(&0);
            let deep = *cols.values().max().unwrap_or(&0);
            worst = worst.min(wide.min(deep) as f64 * l.sheet.mm_per_cell);
        }
        (worst, c.slivers_merged)
    };
    let (plain, merged0) = narrowest(0.0);
    assert_eq!(merged0, 0);
    assert!(plain < 12.0, "the pillar is {plain} mm wide");
    let (cleaned, merged) = narrowest(12.0);
    assert!(merged > 0);
    assert!(cleaned >= 12.0, "a patch {cleaned} mm wide remains");
}

/// Models as people get them, through the command line: an OBJ given alone, its MTL (in the
/// folder) and texture (in a subfolder) found by the names the files give; an ASCII STL, with
/// the warning naming the unit assumed and how to set the size; the STL in a zip. All from the
/// mesh of a shared model, every card verified.
#[test]
fn reads_obj_with_its_mtl_and_texture_stl_and_zip() {
    let m = popup::import::load(
        &[common::shared("building-small-b.glb"), common::shared("Textures/colormap.png")],
        &Default::default(),
    )
    .unwrap();
    let dir = tmp("obj-model");
    std::fs::create_dir_all(dir.join("tex")).unwrap();
    let (mut obj, mut stl) =
        ("mtllib house.mtl\nusemtl paint\n".to_string(), "solid\n".to_string());
    for (t, uv) in m.triangles.iter().zip(&m.surface.uv) {
        for (p, q) in t.iter().zip(uv) {
            obj += &format!("v {} {} {}\nvt {} {}\n", p[0], p[1], p[2], q[0], 1.0 - q[1]);
        }
        obj += "f -3/-3 -2/-2 -1/-1\n";
        stl += "facet normal 0 0 0\nouter loop\n";
        for p in t {
            stl += &format!("vertex {} {} {}\n", p[0] * 1e3, p[1] * 1e3, p[2] * 1e3);
        }
        stl += "endloop\nendfacet\n";
    }
    stl += "endsolid\n";
    std::fs::write(dir.join("house.obj"), &obj).unwrap();
    std::fs::write(
        dir.join("house.mtl"),
        "newmtl paint\nKd 1 1 1\nmap_Kd -s 1 1 1 tex\\colormap.png\n",
    )
    .unwrap();
    std::fs::write(dir.join("tex/colormap.png"), common::model_bytes("Textures/colormap.png"))
        .unwrap();
    std::fs::write(dir.join("house.stl"), &stl).unwrap();
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    z.start_file("model/house.stl", zip::write::SimpleFileOptions::default()).unwrap();
    std::io::Write::write_all(&mut z, stl.as_bytes()).unwrap();
    std::fs::write(dir.join("house.zip"), z.finish().unwrap().into_inner()).unwrap();
    let run = |name: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .arg(dir.join(name))
            .args(["--resolution", "64"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(out.status.success(), "{name}: {text}\n{}", String::from_utf8_lossy(&out.stderr));
        assert!(text.contains("verifier    pass"), "{name}: {text}");
        text
    };
    let text = run("house.obj");
    assert!(!text.contains("warning"), "{text}");
    assert!(!text.contains("colour      none"), "the texture was found: {text}");
    for name in ["house.stl", "house.zip"] {
        let text = run(name);
        assert!(text.contains("colour      none"), "{text}");
        assert!(
            text.contains("were taken as millimetres") && text.contains("--sheet"),
            "{name}: {text}"
        );
    }
    // A zip bomb on the command line: refused, naming the entry.
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let o = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    z.start_file("scene.bin", o).unwrap();
    std::io::Write::write_all(&mut z, &vec![0u8; 32 << 20]).unwrap();
    std::fs::write(dir.join("bomb.zip"), z.finish().unwrap().into_inner()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_popup")).arg(dir.join("bomb.zip")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("'bomb.zip/scene.bin'"), "{err}");
}

#[test]
fn print_cut_writes_four_files_or_refuses_the_card_with_the_figures() {
    let prefix = tmp("pc");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_popup"))
            .args([&model("building-small-b.glb"), "--resolution", "64", "--no-search"])
            .args(args)
            .arg("--print-cut-out")
            .arg(&prefix)
            .output()
            .unwrap()
    };
    let out = run(&["--margin", "31", "--print-cut", "silhouette"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("verifier    pass"), "{text}");
    assert!(text.contains("Type 1, inset 10 mm, length 20 mm, thickness 0.5 mm"), "{text}");
    let file = |s: &str| std::path::PathBuf::from(format!("{}-{s}", prefix.display()));
    let (print, cut) = (file("print.svg"), file("cut.svg"));
    let (print, cut) =
        (std::fs::read_to_string(print).unwrap(), std::fs::read_to_string(cut).unwrap());
    assert_eq!(root_size(&print), root_size(&cut));
    assert!(print.contains(r#"<g id="registration""#) && !cut.contains("registration"));
    assert!(std::fs::read(file("print.pdf")).unwrap().starts_with(b"%PDF-"));
    assert!(std::fs::read_to_string(file("cut.dxf")).unwrap().contains("AC1009"));
    // On A3 at a 10 mm margin the card fills 277 × 400 mm one way: too large for Cricut,
    // nothing written, the figures.
    std::fs::remove_file(file("print.svg")).unwrap();
    let out = run(&["--sheet", "a3", "--print-cut", "cricut"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("171.45 × 234.95 mm") && err.contains("--sheet"), "{err}");
    assert!(!file("print.svg").exists(), "no file written for a refused card");
    let out = run(&["--print-cut", "brother"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("silhouette"));
}

/// `--message` and its flags: a stencil on the backdrop in the SVG and the DXF, reported;
/// a printed two-line message (the `\n` escape) in the SVG; bad text and flags refused.
#[test]
fn the_message_flags_write_the_message_or_refuse_it() {
    let (svg, dxf) = (tmp("msg.svg"), tmp("msg.dxf"));
    let out = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([&model("building-small-b.glb"), "--resolution", "48", "--no-search"])
        .args(["--message", "Hello Bob", "--message-on", "backdrop", "--message-size", "7"])
        .args(["--message-mode", "stencil", "--message-position", "edge", "--svg"])
        .arg(&svg)
        .arg("--dxf")
        .arg(&dxf)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("verifier    pass"), "{text}");
    assert!(
        text.contains("message     8 letters on the backdrop, 7 mm tall")
            && text.contains("stencil of"),
        "{text}"
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(!s.contains("<text>Hello") && !s.contains(r#"id="message""#));
    let d = std::fs::read_to_string(&dxf).unwrap();
    let plain = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([&model("building-small-b.glb"), "--resolution", "48", "--no-search", "--dxf"])
        .arg(tmp("plain.dxf"))
        .output()
        .unwrap();
    assert!(plain.status.success());
    let p = std::fs::read_to_string(tmp("plain.dxf")).unwrap();
    assert!(
        d.matches("POLYLINE").count() >= p.matches("POLYLINE").count() + 8,
        "the pieces are cut"
    );
    // Printed, two lines by the \n escape, after the placement search.
    let out = Command::new(env!("CARGO_BIN_EXE_popup"))
        .args([
            &model("building-small-b.glb"),
            "--resolution",
            "32",
            "--message",
            r"Hi\nthere",
            "--svg",
        ])
        .arg(&svg)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("message     7 letters on the ground") && text.contains("printed"),
        "{text}"
    );
    assert!(std::fs::read_to_string(&svg).unwrap().contains(r#"id="message""#));
    for (flags, want) in [
        (vec!["--message", "Ωmega"], "'Ω' (U+03A9)"),
        (vec!["--message", "x", "--message-on", "roof"], "--message-on roof"),
        (vec!["--message", "x", "--message-mode", "engrave"], "--message-mode engrave"),
        (vec!["--message", "x", "--message-position", "middle"], "unknown message position"),
        (vec!["--message", "x", "--message-size", "100"], "message size 100 mm"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_popup"))
            .args([&model("building-small-b.glb"), "--resolution", "32", "--no-search"])
            .args(&flags)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(want), "{flags:?}: {err}");
    }
}
