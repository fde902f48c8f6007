//! `popup-bench`: times every stage of the pipeline on building-small-c.glb, a dense
//! procedural organic model, the deep building and the worst cases of the path programme
//! (the full-width stair and the wedge: long runs in every column) at N = 64, 128, 256 and
//! 512, and prints a table of medians, peak memory and output sizes; the last column is the
//! placement search (`placement::search`, what the command line runs unless a placement is
//! given), timed apart from the card.
//!
//! `cargo run --release -p popup --bin popup-bench [-- --runs 5] [--sizes 64,128] [--models building-small-c,organic,deep,stair,wedge] [--json out.json] [--no-search]`
//!
//! With `--growth FILE.svg` it instead times everything after voxelization at eleven sizes
//! from 64 to 512, prints the table against N² log N and draws it as a log-log chart.

// The global allocator that counts peak memory is unsafe by nature.
#![allow(unsafe_code)]

// The binaries are native; clippy also builds them for wasm32, where mimalloc is not.
#[cfg(not(target_arch = "wasm32"))]
use mimalloc::MiMalloc as Inner;
use popup::export;
use popup::import::{self, Mesh};
use popup::{pipeline, sample, InputFile, Options};
#[cfg(target_arch = "wasm32")]
use std::alloc::System as Inner;
use std::alloc::{GlobalAlloc, Layout};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts live heap bytes and their peak, allocating with the command line's allocator.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { Inner.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { Inner.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static A: Counting = Counting;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[path = "common/allocator.rs"]
mod allocator;

fn main() {
    // Freed memory is never given back to the system, as in the command line.
    allocator::keep_freed_memory();
    let mut runs = 5usize;
    let mut sizes = vec![64u32, 128, 256, 512];
    let mut models: Vec<String> =
        ["building-small-c", "organic", "deep", "stair", "wedge"].map(String::from).to_vec();
    let mut search = true;
    let mut json_out: Option<String> = None;
    let mut growth_svg: Option<String> = None;
    let mut colour_models: Option<Vec<String>> = None;
    let mut presets_on: Option<Vec<String>> = None;
    let mut threads = 0usize;
    let mut json_rows: Vec<String> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--no-search" {
            search = false;
            continue;
        }
        let v = args.next().unwrap_or_default();
        match a.as_str() {
            "--runs" => runs = v.parse().expect("--runs N"),
            "--sizes" => sizes = v.split(',').map(|s| s.parse().expect("--sizes 64,128")).collect(),
            "--models" => models = v.split(',').map(String::from).collect(),
            "--json" => json_out = Some(v),
            "--growth" => growth_svg = Some(v),
            "--colour" => colour_models = Some(v.split(',').map(String::from).collect()),
            "--presets" => {
                presets_on = Some(if v == "all" {
                    PRESET_MODELS.map(String::from).to_vec()
                } else {
                    v.split(',').map(String::from).collect()
                });
            }
            "--threads" => threads = v.parse().expect("--threads N"),
            _ => {
                eprintln!("usage: popup-bench [--runs N] [--sizes 64,128,...] [--models building-small-c,organic] [--json FILE] [--growth FILE.svg] [--no-search] [--presets all|MODEL|PATH,... [--threads N]]");
                std::process::exit(2);
            }
        }
    }
    let shared = format!("{}/../tests/models", env!("CARGO_MANIFEST_DIR"));
    if let Some(path) = growth_svg {
        growth(&shared, runs, &path);
        return;
    }
    if let Some(m) = presets_on {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let pool =
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            pool.install(|| presets(&shared, runs, &m, rayon::current_num_threads()));
        }
        #[cfg(target_arch = "wasm32")]
        presets(&shared, runs, &m, threads.max(1));
        return;
    }
    if let Some(m) = colour_models {
        colour(&shared, runs, &m, &sizes);
        return;
    }
    println!("runs per row: {runs} (median); one thread; times in ms");
    println!(
        "| model | triangles | grid | N | import | voxelize | visible | realize | refine | support | openings | layout | verify | colour | view | total | outputs | peak MB | SVG KB | FOLD KB | patches | search |"
    );
    println!(
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for model in &models {
        let (files, mesh) = load(&shared, model);
        for &n in &sizes {
            let opts = Options { resolution: n, ..Options::default() };
            let names = [
                "import", "voxelize", "visible", "realize", "refine", "support", "openings",
                "layout", "verify", "colour", "view",
            ];
            // The stages, the pipeline's total, then the outputs.
            let (total_at, outputs_at) = (names.len(), names.len() + 1);
            let mut stage: Vec<Vec<f64>> = vec![Vec::new(); names.len() + 2];
            let mut peak = 0usize;
            let mut out = (0usize, 0usize, 0usize);
            let mut grid = String::new();
            // Untimed runs first, for at least a second (one at least, 20 at most), as in the
            // wasm benchmark, where they let the engine's optimizing tier compile the hot code.
            let warm = std::time::Instant::now();
            let mut warmups = 0;
            while warmups == 0 || (warmups < 20 && warm.elapsed().as_secs_f64() < 1.0) {
                let card = match &files {
                    Some(f) => pipeline::generate(f, &opts),
                    None => pipeline::generate_mesh(&mesh, &opts, &mut |_, _| {}),
                }
                .expect("generate");
                let _ = export::page_outputs(&card.layout, card.colours.as_ref(), model);
                warmups += 1;
            }
            for _ in 0..runs {
                let base = LIVE.load(Ordering::Relaxed);
                PEAK.store(base, Ordering::Relaxed);
                let t = std::time::Instant::now();
                let card = match &files {
                    Some(f) => pipeline::generate(f, &opts),
                    None => pipeline::generate_mesh(&mesh, &opts, &mut |_, _| {}),
                }
                .expect("generate");
                let total = t.elapsed().as_secs_f64() * 1e3;
                // What the page builds from the card: three SVGs, the FOLD file, the 3D mesh.
                let t = std::time::Instant::now();
                let sizes = export::page_outputs(&card.layout, card.colours.as_ref(), model);
                stage[outputs_at].push(t.elapsed().as_secs_f64() * 1e3);
                peak = peak.max(PEAK.load(Ordering::Relaxed) - base);
                for (k, name) in names.iter().enumerate() {
                    let ms = card.timings.iter().find(|x| x.stage == *name).map_or(0.0, |x| x.ms);
                    stage[k].push(ms);
                }
                stage[total_at].push(total);
                out = (sizes.svg_print, sizes.fold, card.layout.patches.len());
                let d = card.layout.dims;
                grid = format!("{}×{}×{}", d.nx, d.ny, d.nz);
            }
            // The placement search (coarse cards, then up to three at full resolution), as
            // the command line runs it when no placement is given; after one untimed run.
            let mut searches = Vec::new();
            for run in 0..=runs {
                if !search {
                    break;
                }
                let t = std::time::Instant::now();
                popup::placement::search(&mesh, &opts, None).expect("placement search");
                if run > 0 {
                    searches.push(t.elapsed().as_secs_f64() * 1e3);
                }
            }
            let search_ms =
                if search { format!("{:.0}", median(&mut searches)) } else { "-".into() };
            let tris = mesh.triangles.len();
            let med: Vec<f64> = stage.iter_mut().map(|v| median(v)).collect();
            let m: Vec<String> = stage.iter_mut().map(|v| format!("{:.1}", median(v))).collect();
            json_rows.push(format!(
                "{{\"model\":\"{model}\",\"n\":{n},\"total\":{:.3},\"realize\":{:.3},\"outputs\":{:.3},\"peakMb\":{:.3},\"search\":{}}}",
                med[total_at],
                med[3],
                med[outputs_at],
                peak as f64 / 1048576.0,
                if search_ms == "-" { "null" } else { &search_ms }
            ));
            println!(
                "| {model} | {tris} | {grid} | {n} | {} | {:.1} | {:.0} | {:.0} | {} | {search_ms} |",
                m.join(" | "),
                peak as f64 / 1048576.0,
                out.0 as f64 / 1024.0,
                out.1 as f64 / 1024.0,
                out.2
            );
        }
    }
    if let Some(path) = json_out {
        std::fs::write(&path, format!("[{}]", json_rows.join(","))).expect("write --json");
    }
}

/// The models of `--presets all`: the shared models, the fixture buildings and the 200 k blob.
const PRESET_MODELS: [&str; 11] = [
    "building-garage",
    "building-small-b",
    "building-small-c",
    "grass-trees-tall",
    "colonnade",
    "bridge",
    "house",
    "stair",
    "pyramid",
    "house-z",
    "organic",
];

/// The whole answer as the command line gives it without a placement (`popup MODEL --for
/// PRESET`, `popup MODEL`): the placement search, whose best card (at full resolution, with
/// the fold budget) is the card; median of `runs` after one untimed run, wall and CPU time
/// of the process (all threads), and what the card came to.
fn presets(shared: &str, runs: usize, models: &[String], threads: usize) {
    use popup::options::Preset;
    println!("the whole answer (placement search + card with its fold budget), median of {runs}, {threads} thread(s); ms");
    println!("| model | triangles | preset | wall ms | CPU ms | N | folds | budget | tries | narrowest mm | view mm | IoU |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for model in models {
        let (_, mesh) = load(shared, model);
        let path = std::path::Path::new(model);
        let label = if path.is_file() {
            path.file_stem().map_or(model.clone(), |s| s.to_string_lossy().into_owned())
        } else {
            model.clone()
        };
        for preset in [Some(Preset::Hand), Some(Preset::Cutter), Some(Preset::Laser), None] {
            let opts = preset.map_or_else(Options::default, |p| p.options());
            let (mut wall, mut cpu) = (Vec::new(), Vec::new());
            let mut card = None;
            for run in 0..=runs {
                let (t, c) = (std::time::Instant::now(), cpu_ms());
                let mut s = popup::placement::search(&mesh, &opts, None).expect("placement search");
                // The confirmed cards come on the model's outlines already (`deliveredMm`).
                let got = s.candidates[0].card.take().expect("the best card");
                let got = if s.candidates[0].delivered_mm.is_some() {
                    got
                } else {
                    popup::pipeline::with_outlines(&mesh, got, &s.candidates[0].apply(&opts))
                        .expect("the best card on the model's outlines")
                };
                assert!(got.report.ok, "{model}: the verifier refused the card");
                if run > 0 {
                    wall.push(t.elapsed().as_secs_f64() * 1e3);
                    cpu.push(cpu_ms() - c);
                }
                card = Some(got);
            }
            let c = card.expect("a card");
            let folds = c.layout.mountains.len() + c.layout.valleys.len();
            let (budget, tries) = match &c.budget {
                Some(b) => (
                    format!(
                        "{} {} ({:.2} mm)",
                        if b.met { "≤" } else { "NOT ≤" },
                        b.max_folds,
                        b.min_feature_mm
                    ),
                    b.tries.to_string(),
                ),
                None => ("-".into(), "-".into()),
            };
            println!(
                "| {label} | {} | {} | {:.0} | {:.0} | {} | {folds} | {budget} | {tries} | {:.2} | {:.2} | {:.3} |",
                mesh.triangles.len(),
                preset.map_or("search (default)", |p| p.name()),
                median(&mut wall),
                median(&mut cpu),
                c.budget.as_ref().map_or(opts.resolution, |b| b.resolution),
                c.cost.narrowest_mm,
                c.view.mean_mm,
                c.view.iou
            );
        }
    }
}

/// CPU time of this process so far (user + system, all threads), ms; 0 where unknown.
fn cpu_ms() -> f64 {
    // /proc/self/stat: fields 14 and 15 (utime, stime) in clock ticks (100 a second here).
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    let rest = stat.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<f64> = rest.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    // After the name: state (not a number, skipped), then ppid … utime is the 12th number.
    match (f.get(10), f.get(11)) {
        (Some(u), Some(s)) => (u + s) * 10.0,
        _ => 0.0,
    }
}

/// The model of a benchmark row: a shared GLB by name, the 200,000-triangle organic blob, a
/// benchmark model (`deep`, `wedge`), a hard building (`stair`, …), or a model file by its
/// path (`--presets /tmp/school_house.glb`), all in memory.
fn load(shared: &str, model: &str) -> (Option<Vec<InputFile>>, Mesh) {
    if model == "organic" {
        return (None, sample::organic(200_000));
    }
    if let Some(mesh) = sample::bench_model(model).or_else(|| sample::hard_building(model)) {
        return (None, mesh);
    }
    // A model file given by its path (a public building fetched for the benchmark, say).
    if std::path::Path::new(model).is_file() {
        let bytes = std::fs::read(model).unwrap_or_else(|e| panic!("cannot read {model}: {e}"));
        let name = std::path::Path::new(model)
            .file_name()
            .map_or_else(|| model.to_string(), |n| n.to_string_lossy().into_owned());
        let files = vec![InputFile { name, bytes }];
        let mesh = import::load(&files, &Default::default())
            .unwrap_or_else(|e| panic!("cannot import {model}: {}", e.message));
        return (Some(files), mesh);
    }
    let path = format!("{shared}/{model}.glb");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let mut files = vec![InputFile { name: format!("{model}.glb"), bytes }];
    // The shared models' texture, so that the card is coloured (DESIGN §3.10).
    let tex = format!("{shared}/Textures/colormap.png");
    if let Ok(bytes) = std::fs::read(&tex) {
        files.push(InputFile { name: "Textures/colormap.png".into(), bytes });
    }
    let mesh = import::load(&files, &Default::default()).expect("import");
    (Some(files), mesh)
}

/// The pipeline with colour off and on, alternating run by run (DESIGN §3.10), and the size of
/// the colour layer as a raster and as vector fills.
fn colour(shared: &str, runs: usize, models: &[String], sizes: &[u32]) {
    println!(
        "colour off and on, alternating, median of {runs}; times in ms; sizes of the print SVG"
    );
    println!("| model | N | total, colour off | total, colour on | ratio | colour stage | colour / total | SVG KB (raster 300 dpi) | SVG KB (vector fills) | SVG KB (no colour) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for model in models {
        let (files, _) = load(shared, model);
        let files = files.expect("a shared model");
        for &n in sizes {
            let on = Options { resolution: n, ..Options::default() };
            let off = Options { colour: false, ..on.clone() };
            let (mut t_off, mut t_on, mut stage) = (Vec::new(), Vec::new(), Vec::new());
            let mut share = Vec::new();
            let mut last = None;
            for _ in 0..runs + 1 {
                let t = std::time::Instant::now();
                let _ = pipeline::generate(&files, &off).expect("generate");
                t_off.push(t.elapsed().as_secs_f64() * 1e3);
                let t = std::time::Instant::now();
                let c = pipeline::generate(&files, &on).expect("generate");
                t_on.push(t.elapsed().as_secs_f64() * 1e3);
                let st = c.timings.iter().find(|x| x.stage == "colour").map_or(0.0, |x| x.ms);
                let all: f64 = c.timings.iter().map(|x| x.ms).sum();
                stage.push(st);
                share.push(st / all);
                last = Some(c);
            }
            // The first pair warms up.
            let (a, b, s) =
                (median(&mut t_off[1..]), median(&mut t_on[1..]), median(&mut stage[1..]));
            let sh = median(&mut share[1..]);
            let c = last.expect("a card");
            let plain = export::svg(&c.layout, popup::options::SvgStyle::Print, model).len();
            let (raster, vector) = match &c.colours {
                Some(col) => (
                    export::svg_coloured(
                        &c.layout,
                        popup::options::SvgStyle::Print,
                        model,
                        Some(&popup::colour::image(&c.layout, col, export::COLOUR_DPI)),
                    )
                    .len(),
                    plain + popup::colour::vector_fills(&c.layout, col).len(),
                ),
                None => (plain, plain),
            };
            println!(
                "| {model} | {n} | {a:.1} | {b:.1} | {:.2} | {s:.1} | {:.0} % | {:.0} | {:.0} | {:.0} |",
                b / a,
                100.0 * sh,
                raster as f64 / 1024.0,
                vector as f64 / 1024.0,
                plain as f64 / 1024.0
            );
        }
    }
}

/// Median time after voxelization (visible to verify) at each size, per series; prints the
/// table with the ratio to N² log N (1 at N = 128) and writes a log-log chart.
fn growth(shared: &str, runs: usize, svg_path: &str) {
    let sizes = [64u32, 80, 96, 128, 160, 192, 256, 320, 384, 448, 512];
    let series: [(&str, &str, f64); 3] = [
        ("building-small-c", "building-small-c", Options::default().min_feature_mm),
        ("building-small-c, no minimum feature", "building-small-c", 0.0),
        ("organic (200,704 triangles)", "organic", Options::default().min_feature_mm),
    ];
    let after_vox = ["visible", "realize", "refine", "layout", "verify"];
    let nlogn = |n: u32| (n as f64).powi(2) * (n as f64).log2();
    let mut table: Vec<Vec<f64>> = Vec::new();
    println!("time after voxelization (visible + realize + refine + layout + verify), median of {runs}, ms");
    println!("| N | {} |", series.iter().map(|s| s.0).collect::<Vec<_>>().join(" | "));
    println!("|---|{}", "---|".repeat(series.len()));
    for &n in &sizes {
        let mut row = Vec::new();
        for (_, model, min_feature) in &series {
            let (files, mesh) = load(shared, model);
            let opts =
                Options { resolution: n, min_feature_mm: *min_feature, ..Options::default() };
            let mut times = Vec::new();
            for run in 0..=runs {
                let card = match &files {
                    Some(f) => pipeline::generate(f, &opts),
                    None => pipeline::generate_mesh(&mesh, &opts, &mut |_, _| {}),
                }
                .expect("generate");
                if run > 0 {
                    times.push(
                        card.timings
                            .iter()
                            .filter(|t| after_vox.contains(&t.stage))
                            .map(|t| t.ms)
                            .sum::<f64>(),
                    );
                }
            }
            row.push(median(&mut times));
        }
        table.push(row);
    }
    let at128 = sizes.iter().position(|&n| n == 128).unwrap_or(0);
    for (k, &n) in sizes.iter().enumerate() {
        let cells: Vec<String> = (0..series.len())
            .map(|j| {
                let rel = (table[k][j] / table[at128][j]) / (nlogn(n) / nlogn(sizes[at128]));
                format!("{:.1} ({rel:.2})", table[k][j])
            })
            .collect();
        println!("| {n} | {} |", cells.join(" | "));
    }
    println!("(in brackets: time ÷ N² log N, 1 at N = 128)");
    std::fs::write(svg_path, growth_chart(&sizes, &series.map(|s| s.0), &table, at128))
        .expect("write the chart");
    println!("chart: {svg_path}");
}

/// A log-log chart of `table` (ms per size and series), with N² log N through each series'
/// point at `anchor` drawn dashed.
fn growth_chart(sizes: &[u32], names: &[&str], table: &[Vec<f64>], anchor: usize) -> String {
    use std::fmt::Write as _;
    let (w, h, left, right, top, bottom) = (640.0, 400.0, 64.0, 16.0, 16.0, 48.0);
    let colours = ["#1f77b4", "#2ca02c", "#d62728"];
    let nlogn = |n: f64| n * n * n.log2();
    let (x0, x1) = ((sizes[0] as f64).log10(), (*sizes.last().unwrap_or(&512) as f64).log10());
    let all: Vec<f64> = table.iter().flatten().copied().filter(|v| *v > 0.0).collect();
    let y0 = all.iter().copied().fold(f64::MAX, f64::min).log10().floor();
    let y1 = all.iter().copied().fold(f64::MIN, f64::max).log10().ceil();
    let px = |n: f64| left + (n.log10() - x0) / (x1 - x0) * (w - left - right);
    let py = |ms: f64| top + (y1 - ms.log10()) / (y1 - y0) * (h - top - bottom);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    for e in (y0 as i32)..=(y1 as i32) {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powi(e);
            if v.log10() > y1 + 1e-9 {
                continue;
            }
            let y = py(v);
            let _ = write!(
                s,
                r##"<line x1="{left}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{v} ms</text>"##,
                w - right,
                left - 4.0,
                y + 4.0
            );
        }
    }
    for &n in sizes {
        let x = px(n as f64);
        let _ = write!(
            s,
            r##"<line x1="{x:.1}" x2="{x:.1}" y1="{top}" y2="{}" stroke="#eee"/><text x="{x:.1}" y="{}" text-anchor="middle">{n}</text>"##,
            h - bottom,
            h - bottom + 16.0
        );
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">N (grid resolution), log scale</text>"#,
        (left + w - right) / 2.0,
        h - 8.0
    );
    for (j, name) in names.iter().enumerate() {
        let c = colours[j % colours.len()];
        let pts: Vec<String> = sizes
            .iter()
            .zip(table)
            .map(|(&n, r)| format!("{:.1},{:.1}", px(n as f64), py(r[j])))
            .collect();
        let _ = write!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            pts.join(" ")
        );
        for p in &pts {
            let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
            let _ = write!(s, r#"<circle cx="{x}" cy="{y}" r="3" fill="{c}"/>"#);
        }
        let k = table[anchor][j] / nlogn(sizes[anchor] as f64);
        let reference: Vec<String> = sizes
            .iter()
            .map(|&n| format!("{:.1},{:.1}", px(n as f64), py(k * nlogn(n as f64))))
            .collect();
        let _ = write!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="1" stroke-dasharray="4 3"/>"#,
            reference.join(" ")
        );
        let ly = top + 14.0 + 16.0 * j as f64;
        let _ = write!(
            s,
            r#"<line x1="{}" x2="{}" y1="{ly}" y2="{ly}" stroke="{c}" stroke-width="2"/><text x="{}" y="{}">{name}</text>"#,
            left + 12.0,
            left + 32.0,
            left + 38.0,
            ly + 4.0
        );
    }
    let ly = top + 14.0 + 16.0 * names.len() as f64;
    let _ = write!(
        s,
        r##"<line x1="{}" x2="{}" y1="{ly}" y2="{ly}" stroke="#555" stroke-dasharray="4 3"/><text x="{}" y="{}">N² log N through each series at N = {}</text></svg>"##,
        left + 12.0,
        left + 32.0,
        left + 38.0,
        ly + 4.0,
        sizes[anchor]
    );
    s.push('\n');
    s
}
