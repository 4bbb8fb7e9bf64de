//! Images made row by row on every core: the bakes at load (src/shading/bake.rs)
//! touch a million texels or more each. On the web (no threads in this
//! build) the rows run in order on the one thread.

/// `f(y)` for each row y in 0..height, concatenated in row order.
pub fn map_rows<T: Send>(height: u32, f: impl Fn(u32) -> Vec<T> + Sync) -> Vec<T> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u32;
        if threads > 1 && height > 1 {
            let per = height.div_ceil(threads);
            let f = &f;
            return std::thread::scope(|s| {
                let parts: Vec<_> = (0..height)
                    .step_by(per as usize)
                    .map(|start| {
                        s.spawn(move || {
                            (start..(start + per).min(height))
                                .flat_map(f)
                                .collect::<Vec<T>>()
                        })
                    })
                    .collect();
                parts
                    .into_iter()
                    .flat_map(|p| p.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                    .collect()
            });
        }
    }
    (0..height).flat_map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_come_back_in_order_whatever_the_split() {
        for h in [0, 1, 2, 3, 7, 64] {
            let v = map_rows(h, |y| vec![y; 3]);
            let want: Vec<u32> = (0..h).flat_map(|y| [y; 3]).collect();
            assert_eq!(v, want);
        }
    }
}
