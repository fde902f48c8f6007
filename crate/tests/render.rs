//! Browser tests of the wgpu renderer, on WebGL2 and on WebGPU (headless Chromium; WebGPU needs
//! `--enable-unsafe-webgpu`, which `crate/webdriver.json` passes).
//!
//! Run: `CHROMEDRIVER=/usr/bin/chromedriver cargo test -p popup --target wasm32-unknown-unknown --test render`
#![cfg(target_arch = "wasm32")]

use popup::folded::{FoldedMesh, LINE_CUT, LINE_MOUNTAIN, LINE_VALLEY};
use popup::render::{Api, Offscreen, Renderer, BACKGROUND};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const W: u32 = 320;
const H: u32 = 240;

const PATCH_GROUND: u32 = 0;
const PATCH_BACKDROP: u32 = 1;
const PATCH_TOP: u32 = 2;
const PATCH_FRONT: u32 = 3;

/// Box: x in [-BX, BX], depth D (y), height BH (z). Sheet: x in [-SX, SX], ground depth SY,
/// backdrop height SZ.
const BX: f32 = 20.0;
const D: f32 = 30.0;
const BH: f32 = 40.0;
const SX: f32 = 60.0;
const SY: f32 = 80.0;
const SZ: f32 = 80.0;

/// A hand-made folded card at 90°: ground and backdrop with the box's footprint cut away, and
/// a box in the middle (its top hangs from the backdrop, its front stands on the ground).
fn card() -> FoldedMesh {
    let mut m = FoldedMesh::default();
    let mut quad = |c: [[f32; 3]; 4], vertical: bool, patch: u32| {
        let base = (m.positions.len() / 3) as u32;
        for p in c {
            m.positions.extend_from_slice(&p);
            m.orientation.push(vertical as u8);
            m.patch.push(patch);
        }
        m.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    };
    // Ground (z = 0): left and right strips, and the strip in front of the box.
    quad([[-SX, 0.0, 0.0], [-BX, 0.0, 0.0], [-BX, SY, 0.0], [-SX, SY, 0.0]], false, PATCH_GROUND);
    quad([[BX, 0.0, 0.0], [SX, 0.0, 0.0], [SX, SY, 0.0], [BX, SY, 0.0]], false, PATCH_GROUND);
    quad([[-BX, D, 0.0], [BX, D, 0.0], [BX, SY, 0.0], [-BX, SY, 0.0]], false, PATCH_GROUND);
    // Backdrop (y = 0): left and right strips, and the strip above the box.
    quad([[-SX, 0.0, 0.0], [-BX, 0.0, 0.0], [-BX, 0.0, SZ], [-SX, 0.0, SZ]], true, PATCH_BACKDROP);
    quad([[BX, 0.0, 0.0], [SX, 0.0, 0.0], [SX, 0.0, SZ], [BX, 0.0, SZ]], true, PATCH_BACKDROP);
    quad([[-BX, 0.0, BH], [BX, 0.0, BH], [BX, 0.0, SZ], [-BX, 0.0, SZ]], true, PATCH_BACKDROP);
    // The box: top (z = BH) and front (y = D).
    quad([[-BX, 0.0, BH], [BX, 0.0, BH], [BX, D, BH], [-BX, D, BH]], false, PATCH_TOP);
    quad([[-BX, D, 0.0], [BX, D, 0.0], [BX, D, BH], [-BX, D, BH]], true, PATCH_FRONT);

    let mut line = |a: [f32; 3], b: [f32; 3], kind: u8| {
        m.lines.extend_from_slice(&a);
        m.lines.extend_from_slice(&b);
        m.line_kind.push(kind);
    };
    line([-SX, 0.0, 0.0], [-BX, 0.0, 0.0], LINE_VALLEY);
    line([BX, 0.0, 0.0], [SX, 0.0, 0.0], LINE_VALLEY);
    line([-BX, 0.0, BH], [BX, 0.0, BH], LINE_VALLEY);
    line([-BX, D, BH], [BX, D, BH], LINE_MOUNTAIN);
    line([-BX, D, 0.0], [BX, D, 0.0], LINE_VALLEY);
    for x in [-BX, BX] {
        line([x, 0.0, BH], [x, D, BH], LINE_CUT);
        line([x, D, 0.0], [x, D, BH], LINE_CUT);
        line([x, 0.0, 0.0], [x, D, 0.0], LINE_CUT);
        line([x, 0.0, 0.0], [x, 0.0, BH], LINE_CUT);
    }
    m.bounds = [-SX, 0.0, 0.0, SX, SY, SZ];
    m
}

fn px(pixels: &[u8], x: u32, y: u32) -> [u8; 3] {
    let i = ((y * W + x) * 4) as usize;
    [pixels[i], pixels[i + 1], pixels[i + 2]]
}

fn near(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol)
}

/// Warm paper: clearly reddish rather than bluish, bright, and not the background.
fn is_paper(c: [u8; 3]) -> bool {
    c[0] as i32 > c[2] as i32 + 8 && c[0] > 150 && !near(c, BACKGROUND, 6)
}

fn pixel_at(p: [f32; 2]) -> (u32, u32) {
    (p[0].round().clamp(0.0, (W - 1) as f32) as u32, p[1].round().clamp(0.0, (H - 1) as f32) as u32)
}

/// Creates an offscreen renderer on exactly `api`; fails the test with a clear message if the
/// browser cannot give that API.
async fn offscreen(api: Api) -> Offscreen {
    match Offscreen::new(api, W, H).await {
        Ok(r) => r,
        Err(e) => panic!(
            "cannot render offscreen with {}: {e}\n(WebGPU in headless Chromium needs --enable-unsafe-webgpu; see crate/webdriver.json)",
            api.name()
        ),
    }
}

async fn check_offscreen(api: Api) {
    let t0 = js_sys::Date::now();
    let mut r = offscreen(api).await;
    assert_eq!(r.backend(), api.name());
    let mesh = card();
    r.set_card(&mesh).expect("set_card");
    r.set_angle(90.0);
    let standing =
        r.render_pixels().await.unwrap_or_else(|e| panic!("{}: render at 90°: {e}", api.name()));
    assert_eq!(standing.len(), (W * H * 4) as usize);

    // The test's geometry keeps the image corners empty: every sheet corner projects inside.
    for p in [[-SX, SY, 0.0], [SX, SY, 0.0], [-SX, 0.0, SZ], [SX, 0.0, SZ]] {
        let q = r.project(p).expect("sheet corner in front of the camera");
        assert!(
            q[0] > 8.0 && q[0] < (W - 8) as f32 && q[1] > 8.0 && q[1] < (H - 8) as f32,
            "{}: corner {p:?} projects to {q:?}",
            api.name()
        );
    }
    // Background at the image corners.
    for (x, y) in [(1, 1), (W - 2, 1), (1, H - 2), (W - 2, H - 2)] {
        let c = px(&standing, x, y);
        assert!(
            near(c, BACKGROUND, 2),
            "{}: pixel ({x}, {y}) is {c:?}, expected the background {BACKGROUND:?}",
            api.name()
        );
    }
    // Card colour at the centre of the box's front face.
    let front = r.project([0.0, D, BH * 0.5]).expect("front face in view");
    let (fx, fy) = pixel_at(front);
    let c_front = px(&standing, fx, fy);
    assert!(
        is_paper(c_front),
        "{}: front face centre ({fx}, {fy}) is {c_front:?}, expected warm paper",
        api.name()
    );
    // ... and on the ground in front of the box, and the box top.
    let ground = r.project([SX * 0.5 + BX * 0.5, SY * 0.7, 0.0]).expect("ground in view");
    let (gx, gy) = pixel_at(ground);
    let c_ground = px(&standing, gx, gy);
    assert!(is_paper(c_ground), "{}: ground ({gx}, {gy}) is {c_ground:?}", api.name());
    // Horizontal faces are lit more than vertical ones.
    assert!(
        c_ground[0] > c_front[0] && c_ground[1] > c_front[1],
        "{}: ground {c_ground:?} not lighter than front {c_front:?}",
        api.name()
    );
    assert_eq!(
        r.pick(front[0], front[1]),
        PATCH_FRONT as i32,
        "{}: pick on the front face",
        api.name()
    );
    assert_eq!(r.pick(ground[0], ground[1]), PATCH_GROUND as i32);
    let top = r.project([0.0, D * 0.5, BH]).expect("top in view");
    assert_eq!(r.pick(top[0], top[1]), PATCH_TOP as i32);
    let back = r.project([-(SX + BX) * 0.5, 0.0, SZ * 0.8]).expect("backdrop in view");
    assert_eq!(r.pick(back[0], back[1]), PATCH_BACKDROP as i32);
    assert_eq!(r.pick(1.0, 1.0), -1);

    // Highlight tints the front face and nothing else there.
    r.set_highlight(PATCH_FRONT as i32);
    let lit = r.render_pixels().await.expect("render highlighted");
    let c_lit = px(&lit, fx, fy);
    let warmth = |c: [u8; 3]| c[0] as i32 - c[2] as i32;
    assert!(
        warmth(c_lit) > warmth(c_front) + 20,
        "{}: highlighted front {c_lit:?} vs {c_front:?}",
        api.name()
    );
    assert_eq!(px(&lit, gx, gy), c_ground, "{}: highlight leaked onto the ground", api.name());
    r.set_highlight(-1);

    // Flat (180°): the box has folded away; the pixels where it stood change.
    r.set_angle(180.0);
    let flat = r.render_pixels().await.expect("render at 180°");
    // (Where the box top was, flat paper of the same shade may now lie: check the front.)
    let box_pixels = [
        [0.0, D, BH * 0.5],
        [-BX * 0.5, D, BH * 0.3],
        [BX * 0.5, D, BH * 0.7],
        [-BX * 0.7, D, BH * 0.8],
        [BX * 0.7, D, BH * 0.2],
    ];
    let mut changed = 0;
    let mut report = Vec::new();
    for p in box_pixels {
        let q = r.camera().project_card(p, 90.0, W, H).expect("box point in view");
        let (x, y) = pixel_at(q);
        let (a, b) = (px(&standing, x, y), px(&flat, x, y));
        if !near(a, b, 12) {
            changed += 1;
        }
        report.push(format!("({x},{y}): {a:?} -> {b:?}"));
    }
    assert!(
        changed == 5,
        "{}: only {changed}/5 box pixels changed at 180°: {}",
        api.name(),
        report.join("; ")
    );
    let differing = standing
        .chunks_exact(4)
        .zip(flat.chunks_exact(4))
        .filter(|(a, b)| !near([a[0], a[1], a[2]], [b[0], b[1], b[2]], 4))
        .count();
    assert!(
        differing > (W * H / 20) as usize,
        "{}: only {differing} pixels changed between 90° and 180°",
        api.name()
    );
    // The flat card is still card where the (flat) box front now lies: (x, D - z, 0).
    let q = r.project([0.0, D, BH * 0.5]).expect("flat front");
    let (x, y) = pixel_at(q);
    assert!(
        is_paper(px(&flat, x, y)),
        "{}: flat front at ({x}, {y}) is {:?}",
        api.name(),
        px(&flat, x, y)
    );
    assert_eq!(r.pick(q[0], q[1]), PATCH_FRONT as i32, "{}: pick on the flat front", api.name());

    // A ghost darkens/blues what it covers, drawn translucent over the card.
    r.set_angle(90.0);
    let ghost: Vec<f32> = vec![-BX, D + 5.0, 0.0, BX, D + 5.0, 0.0, 0.0, D + 5.0, BH * 1.2];
    r.set_ghost(Some(&ghost)).expect("ghost");
    let ghosted = r.render_pixels().await.expect("render with ghost");
    let c_g = px(&ghosted, fx, fy);
    assert!(
        c_g[2] as i32 - c_g[0] as i32 > c_front[2] as i32 - c_front[0] as i32 + 10,
        "{}: ghost over the front {c_g:?} vs {c_front:?}",
        api.name()
    );
    assert!(!near(c_g, [82, 122, 199], 30), "{}: ghost looks opaque: {c_g:?}", api.name());

    web_sys::console::log_1(
        &format!("{}: offscreen checks took {:.0} ms", api.name(), js_sys::Date::now() - t0).into(),
    );
}

#[wasm_bindgen_test]
async fn offscreen_webgl2() {
    check_offscreen(Api::WebGl2).await;
}

#[wasm_bindgen_test]
async fn offscreen_webgpu() {
    check_offscreen(Api::WebGpu).await;
}

#[wasm_bindgen_test]
async fn the_same_picture_on_both_backends() {
    let mesh = card();
    let a =
        popup::render::render_pixels(Api::WebGl2, &mesh, None, 90.0, W, H).await.expect("WebGL2");
    let b = popup::render::render_pixels(Api::WebGpu, &mesh, None, 90.0, W, H)
        .await
        .expect("WebGPU (needs --enable-unsafe-webgpu)");
    // Same orientation (no vertical flip on either) and nearly the same colours.
    let differing = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| !near([p[0], p[1], p[2]], [q[0], q[1], q[2]], 8))
        .count();
    assert!(
        differing < (W * H / 50) as usize,
        "{differing} pixels differ between WebGL2 and WebGPU"
    );
}

fn js_mesh(m: &FoldedMesh) -> JsValue {
    let o = js_sys::Object::new();
    let set = |k: &str, v: JsValue| {
        js_sys::Reflect::set(&o, &k.into(), &v).unwrap();
    };
    set("positions", js_sys::Float32Array::from(&m.positions[..]).into());
    set("orientation", js_sys::Uint8Array::from(&m.orientation[..]).into());
    set("patch", js_sys::Uint32Array::from(&m.patch[..]).into());
    set("indices", js_sys::Uint32Array::from(&m.indices[..]).into());
    set("lines", js_sys::Float32Array::from(&m.lines[..]).into());
    set("lineKind", js_sys::Uint8Array::from(&m.line_kind[..]).into());
    set("bounds", js_sys::Float32Array::from(&m.bounds[..]).into());
    o.into()
}

fn dom_canvas(id: &str) -> web_sys::HtmlCanvasElement {
    let doc = web_sys::window().unwrap().document().unwrap();
    let c: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    c.set_id(id);
    c.set_class_name("view3d");
    c.set_width(W);
    c.set_height(H);
    doc.body().unwrap().append_child(&c).unwrap();
    c
}

async fn check_canvas(r: &mut Renderer, id: &str) {
    let doc = web_sys::window().unwrap().document().unwrap();
    let in_dom = doc.get_element_by_id(id).expect("canvas in the DOM");
    assert_eq!(&in_dom, r.canvas().unchecked_ref::<web_sys::Element>());
    r.set_card(js_mesh(&card())).expect("setCard");
    r.render().expect("render at 90°");
    let front = r.project([0.0, D, BH * 0.5]).unwrap();
    assert_eq!(r.pick_patch(front[0], front[1]), PATCH_FRONT as i32);
    assert_eq!(r.pick_patch(1.0, 1.0), -1);
    r.set_angle(135.0);
    r.set_highlight(PATCH_TOP as i32);
    r.set_ghost(Some(js_sys::Float32Array::from(
        &[0.0f32, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 10.0, 10.0][..],
    )));
    r.orbit(30.0, -10.0);
    r.zoom(1.3);
    r.pan(5.0, 3.0);
    r.render().expect("render at 135°");
    r.reset_view();
    r.resize(200, 150);
    assert_eq!((r.canvas().width(), r.canvas().height()), (200, 150));
    r.render().expect("render after resize");
    r.resize(0, 0); // clamped, no panic
    r.render().expect("render at 1×1");
    r.set_ghost(None);
    // Malformed input is an error, not a panic.
    assert!(r.set_card(JsValue::from_f64(3.0)).is_err());
    let bad = js_mesh(&card());
    js_sys::Reflect::set(
        &bad,
        &"indices".into(),
        &js_sys::Uint32Array::from(&[0u32, 1, 99999][..]).into(),
    )
    .unwrap();
    assert!(r.set_card(bad).is_err());
    let short = js_mesh(&card());
    js_sys::Reflect::set(&short, &"patch".into(), &js_sys::Uint32Array::from(&[0u32][..]).into())
        .unwrap();
    assert!(r.set_card(short).is_err());
    // Plain arrays work too (serde-wasm-bindgen output).
    let m = card();
    let plain = js_mesh(&m);
    let arr = js_sys::Array::new();
    for v in &m.positions {
        arr.push(&JsValue::from_f64(*v as f64));
    }
    js_sys::Reflect::set(&plain, &"positions".into(), &arr).unwrap();
    r.set_card(plain).expect("plain array positions");
    r.render().expect("render after plain-array card");
}

/// WebGL2 on a canvas that already has a 2D context: the renderer swaps in a fresh canvas.
#[wasm_bindgen_test]
async fn canvas_webgl2_replaces_a_used_canvas() {
    let c = dom_canvas("view-gl");
    let _ctx = c.get_context("2d").unwrap().expect("2d context");
    let mut r = Renderer::create(c.clone(), Some("webgl2".into()))
        .await
        .map_err(JsValue::from)
        .expect("WebGL2 renderer");
    assert_eq!(r.backend(), "WebGL2");
    assert_ne!(
        &r.canvas(),
        &c,
        "a canvas with a 2D context cannot get WebGL2: expected a fresh one"
    );
    assert_eq!(r.canvas().class_name(), "view3d");
    assert_eq!((r.canvas().width(), r.canvas().height()), (W, H));
    check_canvas(&mut r, "view-gl").await;
}

/// Automatic choice: WebGPU here (headless Chromium with --enable-unsafe-webgpu).
#[wasm_bindgen_test]
async fn canvas_auto_prefers_webgpu() {
    let c = dom_canvas("view-auto");
    let mut r = Renderer::create(c.clone(), None).await.map_err(JsValue::from).expect("renderer");
    assert_eq!(r.backend(), "WebGPU", "WebGPU should be chosen when the browser has it");
    assert_eq!(&r.canvas(), &c, "WebGPU worked first time: the canvas should be kept");
    check_canvas(&mut r, "view-auto").await;
    assert!(Renderer::create(dom_canvas("view-bad"), Some("vulkan".into())).await.is_err());
}
