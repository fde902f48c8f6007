use popup::card::HOLE;
use popup::options::{Options, Preset};
use popup::pipeline::generate;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).unwrap();
    let files = vec![popup::InputFile { name: "m.glb".into(), bytes }];
    let mut o: Options = Preset::Hand.options();
    o.max_folds = None;
    if let Some(s) = args.get(2) {
        o.smoothing = s.parse().unwrap();
    }
    let c = generate(&files, &o).unwrap();
    if let (Some(a), Some(b)) = (args.get(3), args.get(4)) {
        let a: Vec<i32> = a.split(",").map(|x| x.parse().unwrap()).collect();
        let b: Vec<i32> = b.split(",").map(|x| x.parse().unwrap()).collect();
        around(&c, a[0] as usize, a[1] as usize, b[0], b[1]);
    }
    let l = &c.layout;
    let k = l.sheet.mm_per_cell;
    for (p, patch) in l.patches.iter().enumerate() {
        if p as u32 == l.ground || p as u32 == l.backdrop {
            continue;
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut cells = vec![];
        for &f in &patch.faces {
            let face = &l.faces[f as usize];
            if face.q == HOLE {
                continue;
            }
            cells.push((face.col, face.row, face.q));
            for c in face.corners {
                for a in 0..2 {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a]);
                }
            }
        }
        let w = (hi[0] - lo[0]).min(hi[1] - lo[1]) * k;
        if w < 2.0 {
            println!(
                "patch {p} {:?} w {:.2} mm bbox x {:.2}..{:.2} s {:.2}..{:.2} faces {} first {:?}",
                patch.orientation,
                w,
                lo[0],
                hi[0],
                lo[1],
                hi[1],
                cells.len(),
                &cells[..cells.len().min(6)]
            );
        }
    }
}
#[allow(dead_code)]
pub fn around(c: &popup::pipeline::Card, i0: usize, i1: usize, m0: i32, m1: i32) {
    for m in m0..=m1 {
        let row: Vec<String> = (i0..=i1)
            .map(|i| format!("{:4}/{:<4}", c.realized.get(i, m), c.visible.get(i, m)))
            .collect();
        println!("row {m:4}: {}", row.join(" "));
    }
}
