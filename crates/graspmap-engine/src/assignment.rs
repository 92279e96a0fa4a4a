//! The numbering of assignments (docs/model.md §4, §5): the tuples of `n` distinct
//! candidates out of `k`, one per arm slot, in lexicographic order (slot 0
//! most significant). A sweep's chunks are ranges of these numbers, so the
//! preparation ([`crate::mag`]), the sweep ([`crate::cooperate`]) and the job
//! store's chunks all count the same way.
//!
//! Candidates are indices `0..k`; an assignment is written into a slice of
//! length `n`, `out[slot] = candidate`.

/// `k! / (k - n)!`: the number of assignments of distinct candidates to `n`
/// slots; `None` when it does not fit in a `u64` (0 when `n > k`).
pub fn count(k: usize, n: usize) -> Option<u64> {
    if n > k {
        return Some(0);
    }
    (0..n).try_fold(1u64, |acc, i| acc.checked_mul((k - i) as u64))
}

/// Writes the assignment with lexicographic number `idx` (below
/// [`count`]`(k, out.len())`) into `out`. Costs O(n·k) for n > 2: to walk
/// a range, decode its first number and [`advance`] from there.
pub fn decode(mut idx: u64, k: usize, out: &mut [usize]) {
    let n = out.len();
    if n == 2 {
        let (a, b) = (
            (idx / (k as u64 - 1)) as usize,
            (idx % (k as u64 - 1)) as usize,
        );
        out[0] = a;
        out[1] = b + usize::from(b >= a);
        return;
    }
    for i in 0..n {
        // completions of a prefix of length i + 1: (k-i-1)! / (k-n)!
        let per: u64 = (i + 1..n).map(|j| (k - j) as u64).product();
        let mut digit = (idx / per) as usize;
        idx %= per;
        // the digit-th smallest candidate not used by slots 0..i
        let mut c = 0;
        loop {
            if !out[..i].contains(&c) {
                if digit == 0 {
                    break;
                }
                digit -= 1;
            }
            c += 1;
        }
        out[i] = c;
    }
}

/// Replaces the assignment in `out` by the next one in lexicographic order
/// (the one numbered one higher); `false`, leaving `out` unspecified, when
/// it was the last. O(n²) whatever `k`: the next value of a slot is found
/// within `n` steps, since at most `n - 1` values are taken by the others.
pub fn advance(k: usize, out: &mut [usize]) -> bool {
    let n = out.len();
    for i in (0..n).rev() {
        // The smallest value above out[i] that slots 0..i do not use.
        let taken = |c: usize, out: &[usize]| out[..i].contains(&c);
        let mut c = out[i] + 1;
        while c < k && taken(c, out) {
            c += 1;
        }
        if c < k {
            out[i] = c;
            // The rest: the smallest unused values, in increasing order.
            let mut next = 0;
            for j in i + 1..n {
                while out[..j].contains(&next) {
                    next += 1;
                }
                out[j] = next;
                next += 1;
            }
            return true;
        }
    }
    false
}

/// The ranges of `0..total` with `len` numbers each (the last one shorter;
/// `len` 0 counts as 1): a sweep's chunks.
pub fn ranges(total: u64, len: u64) -> impl Iterator<Item = std::ops::Range<u64>> {
    let len = len.max(1);
    (0..total.div_ceil(len)).map(move |i| i * len..((i + 1) * len).min(total))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every tuple of `n` distinct values out of `k`, in lexicographic
    /// order, by recursion: the definition, written independently.
    fn brute(k: usize, n: usize) -> Vec<Vec<usize>> {
        fn rec(i: usize, k: usize, t: &mut Vec<usize>, all: &mut Vec<Vec<usize>>) {
            if i == t.len() {
                all.push(t.clone());
                return;
            }
            for c in 0..k {
                if !t[..i].contains(&c) {
                    t[i] = c;
                    rec(i + 1, k, t, all);
                }
            }
        }
        let mut all = vec![];
        rec(0, k, &mut vec![0; n], &mut all);
        all
    }

    #[test]
    fn assignments_are_numbered_in_lexicographic_order() {
        for (k, n) in [(4, 1), (5, 2), (5, 3), (4, 4), (6, 4)] {
            let total = count(k, n).expect("small");
            let mut out = vec![0; n];
            let seen: Vec<Vec<usize>> = (0..total)
                .map(|idx| {
                    decode(idx, k, &mut out);
                    out.clone()
                })
                .collect();
            assert_eq!(seen, brute(k, n), "k {k} n {n}");
        }
        assert_eq!(count(16, 2), Some(240));
        assert_eq!(count(7, 3), Some(210));
        assert_eq!(count(2, 3), Some(0));
        assert_eq!(count(100_000, 5), None);
    }

    #[test]
    fn advancing_visits_the_numbers_in_order_and_stops_after_the_last() {
        for (k, n) in [(3, 1), (5, 2), (6, 3), (5, 5), (7, 4)] {
            let all = brute(k, n);
            let mut out = all[0].clone();
            for next in &all[1..] {
                assert!(advance(k, &mut out), "k {k} n {n}");
                assert_eq!(&out, next, "k {k} n {n}");
            }
            assert!(!advance(k, &mut out), "k {k} n {n}: past the last");
        }
    }
}
