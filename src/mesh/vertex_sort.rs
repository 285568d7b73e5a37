//! Sorting half-edge records whose first key is a vertex id, in linear time.
//!
//! Edge tables (validity report, the kernel's patches and result assembly) sort one record per half-edge
//! by `(low vertex, high vertex, …)`. A comparison sort of those tuples is the largest single cost of a
//! boolean on big meshes; a counting pass over the low vertex leaves buckets of a few records each (the
//! valence), which a tiny comparison sort finishes. The result is exactly `items.sort_unstable()`.

use rayon::prelude::*;

/// Sorts `items` into the order of `Ord` (exactly `sort_unstable`), `first(x)` being the first key of
/// that order: by [`sort_by_first_vertex`] where the keys are dense (records a few per key, as the
/// marks of a cut triangle or the candidate pairs of a triangle are), else by a parallel comparison
/// sort.
pub(crate) fn sort_by_first_key<T: Ord + Copy + Send>(items: &mut [T], first: impl Fn(&T) -> u32) {
    let max = items.iter().map(&first).max().unwrap_or(0) as usize;
    if max > 4 * items.len() + 1024 {
        items.par_sort_unstable();
    } else {
        sort_by_first_vertex(items, first);
    }
}

/// Sorts `items` into the order of `Ord`, given that `low(x)` is the first key of that order (records
/// with a smaller `low` come first).
pub(crate) fn sort_by_first_vertex<T: Ord + Copy>(items: &mut [T], low: impl Fn(&T) -> u32) {
    let Some(max) = items.iter().map(&low).max() else {
        return;
    };
    // Counting sort pays off only when the buckets are few per record; otherwise sort directly.
    if max as usize > 4 * items.len() + 1024 {
        items.sort_unstable();
        return;
    }
    let mut start = vec![0u32; max as usize + 2];
    for x in items.iter() {
        start[low(x) as usize + 1] += 1;
    }
    for i in 1..start.len() {
        start[i] += start[i - 1];
    }
    let mut sorted = items.to_vec();
    let mut next = start.clone();
    for x in items.iter() {
        let slot = &mut next[low(x) as usize];
        sorted[*slot as usize] = *x;
        *slot += 1;
    }
    for w in start.windows(2) {
        let bucket = &mut sorted[w[0] as usize..w[1] as usize];
        if bucket.len() > 1 {
            bucket.sort_unstable();
        }
    }
    items.copy_from_slice(&sorted);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_a_comparison_sort() {
        let mut seed = 3u64;
        let mut next = |m: u64| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) % m
        };
        for (n, range) in [(0, 1), (1, 1), (500, 40), (5000, 3000), (300, 1_000_000)] {
            let v: Vec<(u32, u32, bool, u32)> =
                (0..n).map(|i| (next(range) as u32, next(range) as u32, next(2) == 1, i as u32 % 7)).collect();
            let mut expect = v.clone();
            expect.sort_unstable();
            let mut got = v.clone();
            sort_by_first_vertex(&mut got, |x| x.0);
            assert_eq!(got, expect, "n {n}, range {range}");
        }
    }
}
