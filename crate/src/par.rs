//! Independent pieces of work run in parallel natively (`rayon`: the placement search's
//! candidates, DESIGN §1.1), one after another in wasm, where the page runs one thread per
//! worker. Results come back in the order of the inputs either way, so what is made of them
//! is the same as in a serial run. `RAYON_NUM_THREADS=1` runs natively on one thread.

/// `f` of each item, in the items' order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        items.iter().map(f).collect()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn results_come_in_the_order_of_the_items() {
        let items: Vec<u64> = (0..200).collect();
        let got = super::map(&items, |&k| (0..k * 1000).fold(k, |a, b| a ^ b.wrapping_mul(31)));
        let want: Vec<u64> =
            items.iter().map(|&k| (0..k * 1000).fold(k, |a, b| a ^ b.wrapping_mul(31))).collect();
        assert_eq!(got, want);
    }

    /// The placement search gives the same answer on one thread and on four.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn the_placement_search_is_the_same_on_one_thread_and_on_four() {
        let mesh = crate::sample::eaves_house();
        let o = crate::Options { resolution: 48, max_folds: Some(60), ..Default::default() };
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| crate::placement::search(&mesh, &o, None).unwrap())
        };
        let (one, four) = (on(1), on(4));
        assert_eq!(one.tried, four.tried);
        assert_eq!(one.candidates.len(), four.candidates.len());
        for (a, b) in one.candidates.iter().zip(&four.candidates) {
            assert_eq!(
                (a.up_axis, a.rotate_deg, a.ground, a.backdrop, a.score.to_bits()),
                (b.up_axis, b.rotate_deg, b.ground, b.backdrop, b.score.to_bits())
            );
            let (ca, cb) = (a.card.as_ref().unwrap(), b.card.as_ref().unwrap());
            assert!(ca.report.ok && cb.report.ok);
            assert_eq!(ca.realized, cb.realized);
            assert_eq!(ca.budget, cb.budget);
        }
    }
}
