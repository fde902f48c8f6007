//! The benchmark's wasm side (`scripts/bench.sh` runs it in headless Chromium): the same
//! pipeline and models as the native `popup-bench`, so the wasm/native ratio is measured on
//! one machine in one run.

use crate::export;
use crate::import::InputFile;
use crate::import::Mesh;
use crate::pipeline;
use crate::{sample, Options};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs the pipeline `runs` times at resolution `n` on a GLB (`model`) or, when `model` is
/// null, on the procedural model `sample` (`organic`: the 200,000-triangle blob; `deep`,
/// `wedge`, `stair`: as in `popup-bench`). Returns medians per stage and in total (ms), the
/// placement search's median (`search`, ms; 0 unless `search`), the wasm memory size after
/// the runs (bytes: wasm memory never shrinks, so this is the peak so far), output sizes and
/// the patch count.
#[wasm_bindgen(js_name = benchmark)]
pub fn benchmark(
    model: Option<Vec<u8>>,
    sample: &str,
    n: u32,
    runs: u32,
    search: bool,
) -> Result<JsValue, JsError> {
    let opts = Options { resolution: n, ..Options::default() };
    let files = model.map(|bytes| vec![InputFile { name: "model.glb".into(), bytes }]);
    let mesh: Mesh = match &files {
        Some(f) => crate::import::load(f, &opts.limits).map_err(|e| JsError::new(&e.message))?,
        None if sample == "organic" => sample::organic(200_000),
        None => sample::bench_model(sample)
            .or_else(|| sample::hard_building(sample))
            .ok_or_else(|| JsError::new("unknown benchmark model"))?,
    };
    let names = [
        "import", "voxelize", "visible", "realize", "refine", "openings", "layout", "verify",
        "view",
    ];
    // Stages, then the outputs the page builds from a card, then the pipeline's total.
    let mut stage: Vec<Vec<f64>> = vec![Vec::new(); names.len() + 2];
    let total = names.len() + 1;
    let mut sizes = (0usize, 0usize, 0usize);
    // Untimed runs first, for at least a second (one run at least, 20 at most): the engine
    // compiles hot wasm functions with its optimizing tier only after they have run for a
    // while. popup-bench warms up the same way.
    let warm = pipeline::now_ms();
    let mut warmups = 0;
    while warmups == 0 || (warmups < 20 && pipeline::now_ms() - warm < 1000.0) {
        let card = match &files {
            Some(f) => pipeline::generate(f, &opts),
            None => pipeline::generate_mesh(&mesh, &opts, &mut |_, _| {}),
        }
        .map_err(|e| JsError::new(&e.message))?;
        let _ = export::page_outputs(&card.layout, card.colours.as_ref(), "bench");
        warmups += 1;
    }
    for _ in 0..runs.max(1) {
        let t = pipeline::now_ms();
        let card = match &files {
            Some(f) => pipeline::generate(f, &opts),
            None => pipeline::generate_mesh(&mesh, &opts, &mut |_, _| {}),
        }
        .map_err(|e| JsError::new(&e.message))?;
        stage[total].push(pipeline::now_ms() - t);
        for (k, name) in names.iter().enumerate() {
            stage[k].push(card.timings.iter().find(|x| x.stage == *name).map_or(0.0, |x| x.ms));
        }
        let t = pipeline::now_ms();
        let out = export::page_outputs(&card.layout, card.colours.as_ref(), "bench");
        stage[names.len()].push(pipeline::now_ms() - t);
        sizes = (out.svg_print, out.fold, card.layout.patches.len());
    }
    // The placement search, as the page's worker runs it after the plain card.
    let mut searches = Vec::new();
    for run in 0..=runs.max(1) {
        if !search {
            break;
        }
        let t = pipeline::now_ms();
        crate::placement::search(&mesh, &opts, None).map_err(|e| JsError::new(&e.message))?;
        if run > 0 {
            searches.push(pipeline::now_ms() - t);
        }
    }
    let search_ms = if search { median(&mut searches) } else { 0.0 };
    let out = js_sys::Object::new();
    let set = |k: &str, v: JsValue| js_sys::Reflect::set(&out, &k.into(), &v).map(|_| ());
    let st = js_sys::Object::new();
    for (k, name) in names.iter().chain(&["outputs"]).enumerate() {
        js_sys::Reflect::set(&st, &(*name).into(), &median(&mut stage[k]).into())
            .map_err(|_| JsError::new("reflect"))?;
    }
    let memory: js_sys::WebAssembly::Memory = wasm_bindgen::memory().unchecked_into();
    let bytes = memory.buffer().unchecked_into::<js_sys::ArrayBuffer>().byte_length();
    let ok = set("stages", st.into())
        .and(set("total", median(&mut stage[total]).into()))
        .and(set("search", search_ms.into()))
        .and(set("memoryBytes", (bytes as f64).into()))
        .and(set("svgBytes", (sizes.0 as f64).into()))
        .and(set("foldBytes", (sizes.1 as f64).into()))
        .and(set("patches", (sizes.2 as f64).into()))
        .and(set("triangles", (mesh.triangles.len() as f64).into()));
    ok.map_err(|_| JsError::new("could not build the result object"))?;
    Ok(out.into())
}
