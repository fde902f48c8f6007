//! `popup MODEL [MORE FILES...] [options]`: a pop-up card from a glTF, OBJ or STL model (or a
//! zip of one), on the command line.

use popup::export;
use popup::options::{SvgStyle, UpAxis};
use popup::{InputFile, Options};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Freed memory is kept for the next allocation (see `mimalloc` in crate/Cargo.toml). The
/// command line is native; clippy also builds it for wasm32, where it keeps the default.
#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "common/allocator.rs"]
mod allocator;

const USAGE: &str = "\
usage: popup MODEL [MORE FILES...] [options]

MODEL is a .glb, or a .gltf with its .bin files given as MORE FILES (or found beside it); an
.obj with its .mtl files and textures (given, or found by the names the .obj and .mtl give);
an .stl, binary or ASCII (STL has no units: read as millimetres; the card is scaled to the
sheet, so --sheet and --margin set its size); a .zip of any of them, such as a Sketchfab
download (at most 1000 entries, unpacking within --max-bytes, no entry over 1 MiB inflating
more than 100 times: a zip bomb is refused); or sample:NAME for a built-in procedural model
(temple, organic — the benchmark's 200,000-triangle blob —, colonnade, bridge, house, stair,
pyramid, house-z, or the benchmark's deep building and wedge: deep, wedge).

options:
  --resolution N     cells along the model's largest extent, 16 to 512 (default 128)
  --rotate DEG       rotate the model about the vertical axis (default: searched)
  --up y|z           which axis of the file points up (default: detected)
  --ground F         ground height as a fraction of the model's height, 0 to <1 (default: searched)
  --backdrop F       backdrop depth as a fraction of the model's depth, 0 to <1 (default: searched)
  --fit-grid         lay the grid on the model's planes: the cell within 6 % of size / N
                     and the columns shifted so that walls, roofs and ledges fall on grid
                     planes, each surface on its nearest one (boxes exact; the same card
                     for nearby N; models with under 25 % of their area facing an axis
                     keep the plain grid)
  --no-search        no placement search: rotation 0, up y, ground and backdrop 0 unless given
  --smoothing N      Laplacian smoothing passes over the cut lines (default 20; 0 = none)
  --straight-cuts    straighten the cut lines after smoothing: few straight segments
                     between junctions (set by --for hand and cutter); --smooth-cuts: only
                     smooth them
  --grid-cuts        cut lines on the grid only (smoothed, straightened), not placed on the
                     model's own outlines (by default a cut lies where the model's edge is,
                     within the half cell the verifier allows)
  --sheet WxH        sheet size in mm, or a4, a5, letter; add -landscape (default a4)
  --margin MM        empty border around the card on the sheet (default 10)
  --min-feature MM   merge patches narrower than this on the sheet (default 1)
  --relief MM        flatten relief shallower than this into the plane behind (default 0)
  --step MM          draw slopes (roofs, ramps) as steps of about this size on the sheet
                     instead of one-cell stairs (default 0: one-cell stairs)
  --min-island MM2   merge patches smaller than this area into their neighbours (default 0)
  --strict-feature   keep the minimum feature on the cut sheet, after smoothing (slower; set
                     by --for hand and cutter); --loose-feature: one pass on grid cells
  --for TOOL         preset for the tool: hand (2 mm, at most 150 folds, straight cuts),
                     cutter (1 mm, 600 folds, N = 160, straight cuts) or laser (0.3 mm, no
                     limit, N = 256, smoothed cuts); options after it win
  --max-folds N      fold budget: raise the minimum feature, then lower N, until the card has
                     at most N folds (none: no budget)
  --no-openings      do not cut automatic openings (arches, gaps between columns)
  --no-supports      do not hold stairs and stepped roofs by supports at one end
  --no-colour        print the card without the model's colours
  --paper #RRGGBB    the paper's colour: ground, backdrop, what the model leaves (default #ffffff)
  --message TEXT     a message on the card, one or two lines (a newline, or \\n, between
                     them), drawn as letter outlines in every output
  --message-on H     ground (default: near its front edge, tops towards the fold) or
                     backdrop (near its top edge)
  --message-size MM  the letters' cap height (default 6)
  --message-position P  edge (default: the first clear place from the free edge), fold (the
                     first from the fold) or a distance in mm from the free edge
  --message-mode M   print (default: filled letters in the printed outputs) or stencil (the
                     letters cut out, bridges holding their counters)
  --svg PATH         write the layout as SVG
  --style S          SVG style: print, cutter or simulator (default print); simulator also
                     writes the FOLD file for Origami Simulator (every face a triangle)
  --fold PATH        write the card as FOLD 1.2 (crease pattern + folded form)
  --pdf PATH         write the layout as a PDF the size of the sheet (print at 100 %)
  --dxf PATH         write the layout as DXF (AutoCAD R12, mm; layers OUTLINE, CUT, MOUNTAIN,
                     VALLEY) for Silhouette Studio, laser software and CAD
  --perforate P      fold lines as perforations (dashed cuts) in the cutter SVG and the DXF:
                     DASH,GAP in mm, or card (1.5,1), heavy (3,1), paper (1,1.5)
  --separate         also write the cut, score and print parts as their own files beside the
                     SVG (NAME-cut.svg, NAME-score.svg, NAME-print.svg) and the DXF
                     (NAME-cut.dxf, NAME-score.dxf)
  --print-cut M      print then cut for silhouette (Silhouette Studio's Print & Cut: the print
                     with Type 1 registration marks, the card kept clear of them: --margin 31)
                     or cricut (Design Space's Print Then Cut: no marks, the card within
                     6.75 x 9.25 in); writes PREFIX-print.svg, PREFIX-print.pdf (print at
                     100 %), PREFIX-cut.svg and PREFIX-cut.dxf, all in the sheet's frame
  --print-cut-out P  the PREFIX of --print-cut's files (default: the model's name)
  --max-triangles N  raise the triangle limit (default 4000000)
  --max-bytes N      raise the input size limit in bytes (default 268435456)
  --max-resolution N raise the resolution limit (default 512)
  --max-grid-cells N raise the voxel grid limit (default 160000000)
  --max-voxel-work N raise the voxelization work limit (default 200000000)
  --max-image-bytes N   raise the limit on one texture's bytes (default 67108864)
  --max-image-pixels N  raise the limit on one texture's pixels (default 67108864)
  --view-images P    write the depth maps of the view deviation as P-front-card.ppm, …
  --write-glb PATH   also write the input model as GLB (e.g. to open a sample on the page)
  -h, --help         this text";

struct Args {
    files: Vec<PathBuf>,
    opts: Options,
    /// `--rotate`, `--backdrop`, `--ground` or `--up` given: no placement search.
    placed: bool,
    svg: Option<PathBuf>,
    style: SvgStyle,
    fold: Option<PathBuf>,
    glb: Option<PathBuf>,
    view_images: Option<String>,
    pdf: Option<PathBuf>,
    dxf: Option<PathBuf>,
    perforate: Option<export::Perforation>,
    separate: bool,
    print_cut: Option<export::PrintCutMachine>,
    print_cut_out: Option<String>,
}

fn parse_sheet(s: &str) -> Result<(f64, f64), String> {
    let (base, landscape) = match s.strip_suffix("-landscape") {
        Some(b) => (b, true),
        None => (s.strip_suffix("-portrait").unwrap_or(s), false),
    };
    let (w, h) = match base.to_ascii_lowercase().as_str() {
        "a4" => (210.0, 297.0),
        "a5" => (148.0, 210.0),
        "a3" => (297.0, 420.0),
        "letter" => (215.9, 279.4),
        other => {
            let (w, h) = other
                .split_once('x')
                .ok_or_else(|| format!("--sheet {s}: give a4, a5, letter or WIDTHxHEIGHT in mm"))?;
            let num = |v: &str| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("--sheet {s}: '{v}' is not a number of mm"))
            };
            (num(w)?, num(h)?)
        }
    };
    Ok(if landscape { (w.max(h), w.min(h)) } else { (w, h) })
}

fn parse(argv: Vec<String>) -> Result<Args, String> {
    // A preset first, whatever its place: the other options override it.
    let preset = argv.iter().position(|a| a == "--for").map(|k| argv.get(k + 1));
    let base = match preset {
        None => Options::default(),
        Some(None) => return Err("--for needs a value: hand, cutter or laser".into()),
        Some(Some(p)) => popup::options::Preset::parse(p).map_err(|e| e.message)?.options(),
    };
    let mut a = Args {
        files: Vec::new(),
        opts: base,
        placed: false,
        svg: None,
        style: SvgStyle::Print,
        fold: None,
        glb: None,
        view_images: None,
        pdf: None,
        dxf: None,
        perforate: None,
        separate: false,
        print_cut: None,
        print_cut_out: None,
    };
    let mut it = argv.into_iter();
    fn val(it: &mut impl Iterator<Item = String>, flag: &str) -> Result<String, String> {
        it.next().ok_or_else(|| format!("{flag} needs a value"))
    }
    fn num<T: std::str::FromStr>(v: &str, flag: &str) -> Result<T, String> {
        v.parse().map_err(|_| format!("{flag}: '{v}' is not a valid number"))
    }
    while let Some(arg) = it.next() {
        a.placed |=
            ["--rotate", "--ground", "--backdrop", "--up", "--no-search"].contains(&arg.as_str());
        match arg.as_str() {
            "--no-search" => {}
            "-h" | "--help" => return Err(String::new()),
            "--resolution" => a.opts.resolution = num(&val(&mut it, &arg)?, &arg)?,
            "--rotate" => a.opts.rotate_deg = num(&val(&mut it, &arg)?, &arg)?,
            "--ground" => a.opts.ground = num(&val(&mut it, &arg)?, &arg)?,
            "--backdrop" => a.opts.backdrop = num(&val(&mut it, &arg)?, &arg)?,
            "--smoothing" => a.opts.smoothing = num(&val(&mut it, &arg)?, &arg)?,
            "--margin" => a.opts.margin_mm = num(&val(&mut it, &arg)?, &arg)?,
            "--min-feature" => a.opts.min_feature_mm = num(&val(&mut it, &arg)?, &arg)?,
            "--relief" => a.opts.relief_mm = num(&val(&mut it, &arg)?, &arg)?,
            "--step" => a.opts.step_mm = num(&val(&mut it, &arg)?, &arg)?,
            "--min-island" => a.opts.min_island_mm2 = num(&val(&mut it, &arg)?, &arg)?,
            "--straight-cuts" => a.opts.straight_cuts = true,
            "--fit-grid" => a.opts.fit_grid = true,
            "--grid-cuts" => a.opts.outlines = false,
            "--smooth-cuts" => a.opts.straight_cuts = false,
            "--strict-feature" => a.opts.strict_feature = true,
            "--loose-feature" => a.opts.strict_feature = false,
            "--for" => {
                val(&mut it, &arg)?;
            }
            "--max-folds" => {
                let v = val(&mut it, &arg)?;
                a.opts.max_folds = if v == "none" { None } else { Some(num(&v, &arg)?) };
            }
            "--max-triangles" => a.opts.limits.max_triangles = num(&val(&mut it, &arg)?, &arg)?,
            "--max-bytes" => a.opts.limits.max_input_bytes = num(&val(&mut it, &arg)?, &arg)?,
            "--max-resolution" => a.opts.limits.max_resolution = num(&val(&mut it, &arg)?, &arg)?,
            "--max-grid-cells" => a.opts.limits.max_grid_cells = num(&val(&mut it, &arg)?, &arg)?,
            "--max-voxel-work" => a.opts.limits.max_voxel_work = num(&val(&mut it, &arg)?, &arg)?,
            "--up" => {
                a.opts.up_axis = match val(&mut it, &arg)?.as_str() {
                    "y" | "Y" => UpAxis::Y,
                    "z" | "Z" => UpAxis::Z,
                    v => return Err(format!("--up {v}: use y or z")),
                }
            }
            "--sheet" => {
                let (w, h) = parse_sheet(&val(&mut it, &arg)?)?;
                a.opts.sheet_width_mm = w;
                a.opts.sheet_height_mm = h;
            }
            "--message" => a.opts.message = val(&mut it, &arg)?.replace("\\n", "\n"),
            "--message-on" => {
                a.opts.message_on = match val(&mut it, &arg)?.as_str() {
                    "ground" => popup::options::MessageOn::Ground,
                    "backdrop" => popup::options::MessageOn::Backdrop,
                    v => return Err(format!("--message-on {v}: use ground or backdrop")),
                }
            }
            "--message-size" => a.opts.message_size = num(&val(&mut it, &arg)?, &arg)?,
            "--message-position" => {
                a.opts.message_position =
                    popup::options::MessagePosition::parse(&val(&mut it, &arg)?)
                        .map_err(|e| e.message)?;
            }
            "--message-mode" => {
                a.opts.message_mode = match val(&mut it, &arg)?.as_str() {
                    "print" => popup::options::MessageMode::Print,
                    "stencil" => popup::options::MessageMode::Stencil,
                    v => return Err(format!("--message-mode {v}: use print or stencil")),
                }
            }
            "--svg" => a.svg = Some(val(&mut it, &arg)?.into()),
            "--fold" => a.fold = Some(val(&mut it, &arg)?.into()),
            "--no-openings" => a.opts.openings = false,
            "--no-supports" => a.opts.supports = false,
            "--no-colour" => a.opts.colour = false,
            "--paper" => a.opts.paper = val(&mut it, &arg)?,
            "--max-image-bytes" => a.opts.limits.max_image_bytes = num(&val(&mut it, &arg)?, &arg)?,
            "--max-image-pixels" => {
                a.opts.limits.max_image_pixels = num(&val(&mut it, &arg)?, &arg)?;
            }
            "--write-glb" => a.glb = Some(val(&mut it, &arg)?.into()),
            "--pdf" => a.pdf = Some(val(&mut it, &arg)?.into()),
            "--dxf" => a.dxf = Some(val(&mut it, &arg)?.into()),
            "--perforate" => {
                let v = val(&mut it, &arg)?;
                a.perforate = Some(export::Perforation::parse(&v).map_err(|e| e.message)?);
            }
            "--separate" => a.separate = true,
            "--print-cut" => {
                let v = val(&mut it, &arg)?;
                a.print_cut = Some(export::PrintCutMachine::parse(&v).map_err(|e| e.message)?);
            }
            "--print-cut-out" => a.print_cut_out = Some(val(&mut it, &arg)?),
            "--view-images" => a.view_images = Some(val(&mut it, &arg)?),
            "--style" => a.style = SvgStyle::parse(&val(&mut it, &arg)?).map_err(|e| e.message)?,
            s if s.starts_with('-') && s.len() > 1 => return Err(format!("unknown option {s}")),
            _ => a.files.push(arg.into()),
        }
    }
    if a.files.is_empty() {
        return Err("no model given".into());
    }
    if a.separate && a.svg.is_none() && a.dxf.is_none() {
        return Err("--separate splits the --svg or --dxf file: give one of them".into());
    }
    if a.print_cut_out.is_some() && a.print_cut.is_none() {
        return Err("--print-cut-out names the files of --print-cut: give --print-cut too".into());
    }
    if a.separate && a.svg.is_some() && a.style == SvgStyle::Simulator {
        return Err(
            "--separate: Origami Simulator reads one whole file; use --style print or cutter"
                .into(),
        );
    }
    Ok(a)
}

/// Reads the named files; for a lone .gltf also the .bin files its folder holds, for a lone
/// .obj the material libraries it names (`mtllib`) and the textures they name (`map_Kd`),
/// relative to the file that names them, each under the name it is given there.
/// The file names given by the lines of `text` starting with `keyword` (`mtllib`, `map_Kd`):
/// the rest of the line, options (`-s 1 1 1`) and all; [`named_file`] tries its last word too.
fn companions(text: &str, keyword: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        if words.next() != Some(keyword) {
            continue;
        }
        let rest = line.trim_start()[keyword.len()..].trim().to_string();
        if !rest.is_empty() && !out.contains(&rest) {
            out.push(rest);
        }
    }
    out
}

/// The existing file `name` names relative to `dir` (`\\` read as `/`), and the name that
/// found it: the whole name, else its last word.
fn named_file(dir: &Path, name: &str) -> Option<(PathBuf, String)> {
    let name = name.replace('\\', "/");
    let last = name.split_whitespace().last()?.to_string();
    [name.clone(), last].into_iter().map(|n| (dir.join(&n), n)).find(|(p, _)| p.is_file())
}

fn read_inputs(paths: &[PathBuf]) -> Result<Vec<InputFile>, String> {
    let mut files = Vec::new();
    let read = |p: &Path, name: String| -> Result<InputFile, String> {
        let bytes = std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        Ok(InputFile { name, bytes })
    };
    for p in paths {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        files.push(read(p, name)?);
    }
    if paths.len() == 1 && paths[0].extension().is_some_and(|e| e.eq_ignore_ascii_case("gltf")) {
        let dir = paths[0].parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                let p = e.path();
                if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bin")) {
                    let name = e.file_name().to_string_lossy().into_owned();
                    files.push(read(&p, name)?);
                }
            }
        }
    }
    if paths.len() == 1 && paths[0].extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
        let dir = paths[0].parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let obj = String::from_utf8_lossy(&files[0].bytes).into_owned();
        for lib in companions(&obj, "mtllib") {
            // A library or texture that is not there is the reader's warning, not an error.
            let Some((path, lib)) = named_file(dir, &lib) else { continue };
            let mtl = read(&path, lib)?;
            let mtl_dir = path.parent().unwrap_or(dir).to_path_buf();
            let text = String::from_utf8_lossy(&mtl.bytes).into_owned();
            files.push(mtl);
            for tex in companions(&text, "map_Kd") {
                if let Some((path, tex)) = named_file(&mtl_dir, &tex) {
                    if !files.iter().any(|f| f.name == tex) {
                        files.push(read(&path, tex)?);
                    }
                }
            }
        }
    }
    Ok(files)
}

/// The built-in model `sample:NAME`, if MODEL names one.
fn sample_model(path: &Path) -> Result<Option<popup::import::Mesh>, String> {
    let Some(name) = path.to_str().and_then(|p| p.strip_prefix("sample:")) else {
        return Ok(None);
    };
    match name {
        "temple" => Ok(Some(popup::sample::temple())),
        "temple-colour" => Ok(Some(popup::sample::temple_coloured())),
        "organic" => Ok(Some(popup::sample::organic(200_000))),
        _ => popup::sample::hard_building(name)
            .or_else(|| popup::sample::bench_model(name))
            .map(Some)
            .ok_or_else(|| {
                format!(
                    "unknown sample '{name}': use temple, temple-colour, organic or one of {}, {}",
                    popup::sample::HARD_BUILDINGS.join(", "),
                    popup::sample::BENCH_MODELS.join(", ")
                )
            }),
    }
}

fn run(mut a: Args) -> Result<(), String> {
    let t0 = std::time::Instant::now();
    let mut import_ms = None;
    let mesh = match sample_model(&a.files[0])? {
        Some(mesh) => mesh,
        None => {
            let files = read_inputs(&a.files)?;
            let t = std::time::Instant::now();
            let mesh = popup::import::load(&files, &a.opts.limits).map_err(|e| e.message)?;
            import_ms = Some(t.elapsed().as_secs_f64() * 1e3);
            mesh
        }
    };
    if let Some(p) = &a.glb {
        std::fs::write(p, popup::sample::glb(&mesh))
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    let mut search_line = None;
    let mut searched = None;
    if !a.placed {
        let mut s = popup::placement::search(&mesh, &a.opts, None).map_err(|e| e.message)?;
        a.opts = s.candidates[0].apply(&a.opts);
        // The search's cards have no message: the card is made again with it.
        // The confirmed cards come on the model's outlines already (`delivered_mm`).
        let delivered = s.candidates[0].delivered_mm.is_some();
        searched = match s.candidates[0].card.take().filter(|_| a.opts.message.is_empty()) {
            Some(c) if delivered => Some(c),
            Some(c) => {
                Some(popup::pipeline::with_outlines(&mesh, c, &a.opts).map_err(|e| e.message)?)
            }
            None => None,
        };
        let best = &s.candidates[0];
        let alt: Vec<String> = s.candidates[1..]
            .iter()
            .map(|c| format!("{}° / {} / {}", c.rotate_deg, c.backdrop, c.ground))
            .collect();
        search_line = Some(format!(
            "placement   searched: up {}, rotate {}°, backdrop {}, ground {} (best of {} placements, {:.0} ms; {}; others: {})",
            if best.up_axis == UpAxis::Z { "z" } else { "y" },
            best.rotate_deg,
            best.backdrop,
            best.ground,
            s.tried,
            s.ms,
            match s.walls {
                Some(w) => format!(
                    "walls {}° off the axes, strength {:.2}{}",
                    -w.rotate_deg + 0.0,
                    w.strength,
                    if w.dominate() { "" } else { ", not dominant" }
                ),
                None => "no walls".to_string(),
            },
            if alt.is_empty() { "none".to_string() } else { alt.join(", ") }
        ));
    }
    let mut card = match searched {
        Some(c) => c,
        None => {
            popup::pipeline::generate_mesh(&mesh, &a.opts, &mut |_, _| {}).map_err(|e| e.message)?
        }
    };
    if let Some(ms) = import_ms {
        card.timings.insert(0, popup::pipeline::Timing { stage: "import", ms });
    }
    let model = Some(mesh);
    let total = t0.elapsed().as_secs_f64() * 1e3;
    let l = &card.layout;
    let title =
        a.files[0].file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    println!("model       {} ({} triangles)", a.files[0].display(), card.triangles);
    let f = &card.grid_fit;
    let laid = if !a.opts.fit_grid {
        "as it falls (--fit-grid lays it on the model's planes)".to_string()
    } else if f.planar >= popup::voxelize::MIN_PLANAR {
        format!(
            "laid on the model's planes ({:.0} % of its area): {:.2} cells from grid planes (rms; {:.2} at size / N)",
            100.0 * f.planar,
            f.misfit.sqrt(),
            f.misfit_before.sqrt()
        )
    } else {
        format!(
            "as it falls: {:.0} % of the model's area faces an axis, too little to lay it on",
            100.0 * f.planar
        )
    };
    println!(
        "grid        {} × {} × {} cells of {:.4} model units (N = {}), {laid}",
        l.dims.nx, l.dims.ny, l.dims.nz, card.cell_size, a.opts.resolution
    );
    match &search_line {
        Some(line) => println!("{line}"),
        None => println!(
            "placement   as given: up {}, rotate {}°, backdrop {}, ground {}",
            if a.opts.up_axis == UpAxis::Z { "z" } else { "y" },
            a.opts.rotate_deg,
            a.opts.backdrop,
            a.opts.ground
        ),
    }
    println!("patches     {}", l.patches.len());
    println!("folds       {} mountain, {} valley", l.mountains.len(), l.valleys.len());
    println!("cuts        {}", l.cuts.len());
    for h in &card.held {
        println!(
            "supports    {} steps held across columns {}..{} by {} supports {} columns wide at the {} end",
            h.steps,
            h.columns.0,
            h.columns.1,
            h.supports,
            h.support_cols,
            if h.at_left { "left" } else { "right" }
        );
    }
    let area: f64 = card.openings.iter().map(|o| o.area_mm2).sum::<f64>() + 0.0;
    println!("openings    {} cut automatically ({:.0} mm² in all)", card.openings.len(), area);
    let k = &card.cost;
    println!(
        "cutting     {} cut lines, {:.0} mm of cut, {} corners; narrowest feature {:.1} mm; about {:.0} min by hand (knife {} mm/s, {} s a corner, {} s a fold)",
        k.cut_lines,
        k.cut_length_mm,
        k.corners,
        k.narrowest_mm,
        k.hand_minutes,
        popup::cost::KNIFE_MM_PER_S,
        popup::cost::CORNER_S,
        popup::cost::FOLD_S
    );
    if let Some(b) = &card.budget {
        println!(
            "budget      at most {} folds: {} (minimum feature {:.2} mm, N = {}, {} cards grown)",
            b.max_folds,
            if b.met { "met" } else { "NOT met" },
            b.min_feature_mm,
            b.resolution,
            b.tries
        );
    }
    let mut why = format!("narrower than {} mm", a.opts.min_feature_mm);
    if a.opts.relief_mm > 0.0 {
        why += &format!(", relief under {} mm", a.opts.relief_mm);
    }
    if a.opts.min_island_mm2 > 0.0 {
        why += &format!(", islands under {} mm²", a.opts.min_island_mm2);
    }
    println!("detail      {} patches merged ({why})", card.slivers_merged);
    if card.steps.cells >= 2 {
        println!(
            "steps       {} slopes drawn as steps of {} cells ({:.1} mm), {} folds fewer in S0",
            card.steps.runs,
            card.steps.cells,
            card.steps.cells as f64 * card.layout.sheet.mm_per_cell,
            card.steps.creases_saved
        );
    }
    println!(
        "fidelity    E(S,S0) = {:.1} cells, mean deviation {:.3} cells per base face, S = S0 on {:.1} %",
        card.fidelity.error,
        card.fidelity.mean_deviation,
        card.fidelity.exact_share * 100.0
    );
    let v = &card.view;
    let per_view: Vec<String> = v
        .views
        .iter()
        .map(|f| format!("{} {:.2} mm / IoU {:.3}", f.view, f.mean_mm, f.iou))
        .collect();
    println!(
        "view        deviation {:.2} mm, silhouette IoU {:.3} ({})",
        v.mean_mm,
        v.iou,
        per_view.join(", ")
    );
    if let Some(mesh) = &model {
        // Only a card that clips the model at its ground or backdrop has another figure here;
        // otherwise the whole model is the one the view above was measured against.
        let placed = popup::pipeline::placed_model(mesh, &card.placement);
        if popup::placement::clips_model(&card, &placed) {
            let (w, _) = popup::placement::against_whole(&card, mesh);
            println!(
                "            against the whole model (not clipped at ground and backdrop): {:.2} mm, IoU {:.3}",
                w.mean_mm, w.iou
            );
        } else {
            println!("            the whole model: nothing clipped at ground and backdrop");
        }
    }
    println!(
        "verifier    {} ({} patches, {} degrees of freedom)",
        if card.report.ok { "pass" } else { "FAIL" },
        card.report.patches,
        card.report.degrees_of_freedom
    );
    println!(
        "sheet       {:.0} × {:.0} mm, {:.3} mm per cell",
        l.sheet.width_mm, l.sheet.height_mm, l.sheet.mm_per_cell
    );
    match &card.colours {
        Some(c) => println!(
            "colour      {} of {} faces from the model, paper #{:02x}{:02x}{:02x}",
            c.hits,
            c.faces.len(),
            c.paper[0],
            c.paper[1],
            c.paper[2]
        ),
        None => println!("colour      none"),
    }
    if let Some(m) = &l.message {
        let on = if m.on == popup::options::MessageOn::Ground { "ground" } else { "backdrop" };
        let how = match m.mode {
            popup::options::MessageMode::Print => "printed".to_string(),
            popup::options::MessageMode::Stencil => {
                format!("a stencil of {} pieces, {:.2} mm bridges", m.pieces.len(), m.bridge_mm)
            }
        };
        println!(
            "message     {} letters on the {on}, {} mm tall, {:.1} mm from its free edge, {how}",
            m.glyphs.len(),
            m.size_mm,
            m.from_edge_mm
        );
    }
    for w in &card.warnings {
        println!("warning     {w}");
    }
    let stages: Vec<String> =
        card.timings.iter().map(|t| format!("{} {:.1}", t.stage, t.ms)).collect();
    println!("time (ms)   {} | total {:.1}", stages.join(", "), total);
    if let (Some(prefix), Some(mesh)) = (&a.view_images, &model) {
        let placed = popup::pipeline::placed_model(mesh, &card.placement);
        for (name, elev) in popup::view::VIEWS {
            let (w, h, card_img, model_img) = popup::view::depth_images(l, &placed, elev);
            for (what, img) in [("card", card_img), ("model", model_img)] {
                let path = format!("{prefix}-{name}-{what}.ppm");
                let mut bytes = format!("P6\n{w} {h}\n255\n").into_bytes();
                bytes.extend_from_slice(&img);
                std::fs::write(&path, bytes).map_err(|e| format!("cannot write {path}: {e}"))?;
                println!("wrote       {path}");
            }
        }
    }
    let image = card.colours.as_ref().map(|c| popup::colour::image(l, c, export::COLOUR_DPI));
    let perf = a.perforate.as_ref();
    // Print then cut first: a card it cannot take is an error before any file is written.
    let print_cut = match a.print_cut {
        Some(m) => {
            Some((m, export::print_cut(l, &title, image.as_ref(), perf, m).map_err(|e| e.message)?))
        }
        None => None,
    };
    if let Some(p) = &a.pdf {
        std::fs::write(p, export::pdf_coloured(l, &title, image.as_ref()))
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        println!("wrote       {}", p.display());
    }
    let write = |p: &Path, bytes: &[u8], what: &str| -> Result<(), String> {
        std::fs::write(p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        println!("wrote       {}{what}", p.display());
        Ok(())
    };
    if let Some(p) = &a.svg {
        let svg = |part| export::svg_part(l, a.style, &title, image.as_ref(), perf, part);
        let note = match (perf, a.style) {
            (Some(_), SvgStyle::Cutter) => ", folds perforated",
            (Some(_), _) => ", folds as fold lines (perforations: --style cutter)",
            _ => "",
        };
        write(p, svg(export::Part::All).as_bytes(), &format!(" ({} style{note})", a.style.name()))?;
        if a.separate {
            for (part, suffix) in export::Part::SEPARATE {
                if part == export::Part::Print && image.is_none() {
                    println!("            no {suffix} file: the card has no colours to print");
                    continue;
                }
                write(&beside(p, suffix), svg(part).as_bytes(), &format!(" ({suffix} only)"))?;
            }
        }
    }
    if let Some(p) = &a.dxf {
        let note = if perf.is_some() { " (folds perforated)" } else { "" };
        write(p, export::dxf(l, perf, export::Part::All).as_bytes(), note)?;
        if a.separate {
            for (part, suffix) in export::Part::SEPARATE {
                if part != export::Part::Print {
                    let text = export::dxf(l, perf, part);
                    write(&beside(p, suffix), text.as_bytes(), &format!(" ({suffix} only)"))?;
                }
            }
        }
    }
    if let Some((m, files)) = print_cut {
        let prefix = a.print_cut_out.clone().unwrap_or_else(|| export::file_stem(&title));
        let (x0, y0) = card_origin_mm(l);
        match m {
            export::PrintCutMachine::Silhouette => {
                use export::print_cut::*;
                println!(
                    "print-cut   Silhouette Studio: page {} × {} mm, Registration Marks on, Type 1, inset {} mm, length {} mm, thickness {} mm; the cut's outline at ({x0:.2}, {y0:.2}) mm from the page's top-left corner",
                    l.sheet.width_mm, l.sheet.height_mm, SILHOUETTE_INSET_MM, SILHOUETTE_LENGTH_MM, SILHOUETTE_THICKNESS_MM
                );
            }
            export::PrintCutMachine::Cricut => println!(
                "print-cut   Cricut Design Space: upload the print as a Print Then Cut image and the cut, both at 100 %; line them up by the card's outline and Attach them"
            ),
        }
        for (name, bytes) in export::print_cut::print_cut_named(files, "") {
            let p = PathBuf::from(format!("{prefix}{name}"));
            write(&p, &bytes, &format!(" (print then cut, {})", m.name()))?;
        }
    }
    if let Some(p) = &a.fold {
        let text = if a.style == SvgStyle::Simulator {
            export::fold_file_simulator(l, &title, Some(&card.placement))
        } else {
            export::fold_file_placed(l, &title, &card.placement)
        };
        std::fs::write(p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        println!("wrote       {}", p.display());
    }
    Ok(())
}

/// The top-left corner of the card's outline on the sheet, mm (x right, y down).
fn card_origin_mm(l: &popup::layout::Layout) -> (f64, f64) {
    let (lo, hi) = l.bounds();
    let (a, b) = (l.sheet.to_mm(lo), l.sheet.to_mm(hi));
    (a[0].min(b[0]), a[1].min(b[1]))
}

/// `DIR/NAME-SUFFIX.EXT` for `DIR/NAME.EXT`.
fn beside(p: &Path, suffix: &str) -> PathBuf {
    let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match p.extension() {
        Some(e) => format!("{stem}-{suffix}.{}", e.to_string_lossy()),
        None => format!("{stem}-{suffix}"),
    };
    p.with_file_name(name)
}

fn main() -> ExitCode {
    allocator::keep_freed_memory();
    let args = match parse(std::env::args().skip(1).collect()) {
        Ok(a) => a,
        Err(msg) if msg.is_empty() => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(msg) => {
            eprintln!("popup: {msg}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("popup: error: {msg}");
            ExitCode::FAILURE
        }
    }
}
