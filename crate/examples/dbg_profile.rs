use popup::options::Options;
use popup::pipeline::generate_mesh;
use popup::{placement, sample};
fn runs(col: &[i32], m0: i32) -> String {
    let mut out = String::new();
    let mut start = 0;
    for k in 1..=col.len() {
        if k == col.len() || col[k] != col[start] {
            out += &format!("[{}..{} q{}] ", start as i32 + m0, k as i32 - 1 + m0, col[start]);
            start = k;
        }
    }
    out
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mesh = sample::hard_building(&args[1]).unwrap();
    let mut o = Options::default();
    if args.len() > 3 {
        o.resolution = args[3].parse().unwrap();
    }
    if args.get(4).map(|s| s == "search").unwrap_or(false) {
        o = placement::search(&mesh, &o, None).unwrap().candidates[0].apply(&o);
    }
    let c = generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
    s0_view(&c, &mesh);
    let m0 = c.layout.dims.m_min();
    let cols: Vec<usize> = args[2].split(',').map(|s| s.parse().unwrap()).collect();
    println!("dims {:?} view {:?}", c.layout.dims, c.view);
    for i in cols {
        println!(
            "col {i}\n S0 {}\n S  {}",
            runs(c.visible.column(i), m0),
            runs(c.realized.column(i), m0)
        );
    }
}
#[allow(dead_code)]
fn s0_view(c: &popup::pipeline::Card, mesh: &popup::import::Mesh) {
    use popup::lattice::Vertices;
    let l =
        popup::layout::build(&c.visible, &Vertices::lattice(c.visible.dims), [210.0, 297.0], 10.0);
    let placed = popup::pipeline::placed_model(mesh, &c.placement);
    println!("S0 view {:?}", popup::view::view_deviation(&l, &placed));
}
