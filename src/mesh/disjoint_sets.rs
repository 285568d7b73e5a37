//! Disjoint sets over `u32` ids: union–find with path halving. The smaller root always wins, so a
//! class's representative does not depend on the order of the unions and every output built from
//! it (fans, patches, weld groups, smoothing groups) stays deterministic.

/// `n` singleton sets: `parent[i] == i`.
pub fn disjoint_sets(n: u32) -> Vec<u32> {
    (0..n).collect()
}

/// The representative of `x`'s set.
pub fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let grand = parent[parent[x as usize] as usize];
        parent[x as usize] = grand;
        x = grand;
    }
    x
}

/// Joins the sets of `a` and `b` under the smaller root.
pub fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smaller_root_wins_in_any_order() {
        let mut p = disjoint_sets(5);
        union(&mut p, 4, 3);
        union(&mut p, 3, 1);
        assert_eq!(find(&mut p, 4), 1);
        let mut q = disjoint_sets(5);
        union(&mut q, 1, 3);
        union(&mut q, 3, 4);
        assert_eq!(find(&mut q, 4), 1);
        assert_eq!(find(&mut q, 2), 2);
    }
}
