//! `popup-bench`: times every stage of the pipeline on building-small-c.glb and a dense
//! procedural organic model at N = 64, 128, 256 and 512, and prints a table of medians,
//! peak memory and output sizes.
//!
//! `cargo run --release -p popup --bin popup-bench [-- --runs 5] [--sizes 64,128] [--models c,organic] [--json out.json]`

use popup::export;
use popup::import::{self, Mesh};
use popup::{pipeline, sample, InputFile, Options};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts live heap bytes and their peak.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static A: Counting = Counting;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut runs = 5usize;
    let mut sizes = vec![64u32, 128, 256, 512];
    let mut models = vec!["building-small-c".to_string(), "organic".to_string()];
    let mut json_out: Option<String> = None;
    let mut json_rows: Vec<String> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let v = args.next().unwrap_or_default();
        match a.as_str() {
            "--runs" => runs = v.parse().expect("--runs N"),
            "--sizes" => sizes = v.split(',').map(|s| s.parse().expect("--sizes 64,128")).collect(),
            "--models" => models = v.split(',').map(String::from).collect(),
            "--json" => json_out = Some(v),
            _ => {
                eprintln!("usage: popup-bench [--runs N] [--sizes 64,128,...] [--models building-small-c,organic]");
                std::process::exit(2);
            }
        }
    }
    let shared = format!("{}/../../shared/models", env!("CARGO_MANIFEST_DIR"));
    println!("runs per row: {runs} (median); one thread; times in ms");
    println!(
        "| model | triangles | N | import | voxelize | visible | realize | refine | layout | verify | total | outputs | peak MB | SVG KB | FOLD KB | patches |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for model in &models {
        let (files, mesh): (Option<Vec<InputFile>>, Mesh) = if model == "organic" {
            (None, sample::organic(200_000))
        } else {
            let path = format!("{shared}/{model}.glb");
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
            let files = vec![InputFile { name: format!("{model}.glb"), bytes }];
            let mesh = import::load(&files, &Default::default()).expect("import");
            (Some(files), mesh)
        };
        for &n in &sizes {
            let opts = Options { resolution: n, ..Options::default() };
            let mut stage: Vec<Vec<f64>> = vec![Vec::new(); 9];
            let mut peak = 0usize;
            let mut out = (0usize, 0usize, 0usize);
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
                let _ = export::page_outputs(&card.layout, model);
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
                let sizes = export::page_outputs(&card.layout, model);
                stage[8].push(t.elapsed().as_secs_f64() * 1e3);
                peak = peak.max(PEAK.load(Ordering::Relaxed) - base);
                let names = ["import", "voxelize", "visible", "realize", "refine", "layout", "verify"];
                for (k, name) in names.iter().enumerate() {
                    let ms = card.timings.iter().find(|x| x.stage == *name).map_or(0.0, |x| x.ms);
                    stage[k].push(ms);
                }
                stage[7].push(total);
                out = (sizes.svg_print, sizes.fold, card.layout.patches.len());
            }
            let tris = mesh.triangles.len();
            let med: Vec<f64> = stage.iter_mut().map(|v| median(v)).collect();
            json_rows.push(format!(
                "{{\"model\":\"{model}\",\"n\":{n},\"total\":{:.3},\"realize\":{:.3},\"outputs\":{:.3},\"peakMb\":{:.3}}}",
                med[7],
                med[3],
                med[8],
                peak as f64 / 1048576.0
            ));
            let m: Vec<String> = stage.iter_mut().map(|v| format!("{:.1}", median(v))).collect();
            println!(
                "| {model} | {tris} | {n} | {} | {:.1} | {:.0} | {:.0} | {} |",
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
