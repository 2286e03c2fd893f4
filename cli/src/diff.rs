//! A unified diff of two texts, line by line, for `vfc fmt --check`.
//!
//! The common prefix and suffix are set aside, and the lines between are
//! matched by their longest common subsequence; beyond 2000 lines on a side
//! the middle is shown as removed and added whole (a formatting change rarely
//! spans that much, and the table would need the square of it).

/// Lines of context around each change.
const CONTEXT: usize = 3;

/// Longest middle matched line by line.
const MATCHED: usize = 2000;

#[derive(Clone, Copy, PartialEq)]
enum Op {
    Keep,
    Remove,
    Add,
}

/// The edit script from `a` to `b`: each line of either, tagged.
fn script<'t>(a: &[&'t str], b: &[&'t str]) -> Vec<(Op, &'t str)> {
    let pre = a.iter().zip(b).take_while(|(x, y)| x == y).count();
    let suf = a[pre..]
        .iter()
        .rev()
        .zip(b[pre..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    let (ma, mb) = (&a[pre..a.len() - suf], &b[pre..b.len() - suf]);
    let mut out: Vec<(Op, &str)> = a[..pre].iter().map(|l| (Op::Keep, *l)).collect();
    if ma.len() > MATCHED || mb.len() > MATCHED {
        out.extend(ma.iter().map(|l| (Op::Remove, *l)));
        out.extend(mb.iter().map(|l| (Op::Add, *l)));
    } else {
        // lcs[i][j]: common subsequence of ma[i..] and mb[j..].
        let w = mb.len() + 1;
        let mut lcs = vec![0u32; (ma.len() + 1) * w];
        for i in (0..ma.len()).rev() {
            for j in (0..mb.len()).rev() {
                lcs[i * w + j] = if ma[i] == mb[j] {
                    lcs[(i + 1) * w + j + 1] + 1
                } else {
                    lcs[(i + 1) * w + j].max(lcs[i * w + j + 1])
                };
            }
        }
        let (mut i, mut j) = (0, 0);
        while i < ma.len() || j < mb.len() {
            if i < ma.len() && j < mb.len() && ma[i] == mb[j] {
                out.push((Op::Keep, ma[i]));
                (i, j) = (i + 1, j + 1);
            } else if j < mb.len() && (i == ma.len() || lcs[i * w + j + 1] > lcs[(i + 1) * w + j]) {
                // Removals before additions where both keep as much.
                out.push((Op::Add, mb[j]));
                j += 1;
            } else {
                out.push((Op::Remove, ma[i]));
                i += 1;
            }
        }
    }
    out.extend(a[a.len() - suf..].iter().map(|l| (Op::Keep, *l)));
    out
}

/// `old` against `new` as a unified diff with `path` in its header; empty
/// when they are equal.
pub fn unified(path: &str, old: &str, new: &str) -> String {
    if old == new {
        return String::new();
    }
    let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
    let ops = script(&a, &b);
    let mut out = format!("--- {path}\n+++ {path} (formatted)\n");
    // Line numbers (from 1) in `a` and `b` before each op.
    let mut at = Vec::with_capacity(ops.len());
    let (mut la, mut lb) = (1, 1);
    for (op, _) in &ops {
        at.push((la, lb));
        match op {
            Op::Keep => (la, lb) = (la + 1, lb + 1),
            Op::Remove => la += 1,
            Op::Add => lb += 1,
        }
    }
    let changed: Vec<usize> = (0..ops.len()).filter(|&k| ops[k].0 != Op::Keep).collect();
    let mut k = 0;
    while k < changed.len() {
        let start = changed[k].saturating_sub(CONTEXT);
        let mut end = changed[k];
        while k < changed.len() && changed[k] <= end + 2 * CONTEXT {
            end = changed[k];
            k += 1;
        }
        let end = (end + CONTEXT + 1).min(ops.len());
        let count = |op: Op| ops[start..end].iter().filter(|(o, _)| *o == op).count();
        let (keep, removed, added) = (count(Op::Keep), count(Op::Remove), count(Op::Add));
        let (sa, sb) = at[start];
        out += &format!("@@ -{sa},{} +{sb},{} @@\n", keep + removed, keep + added);
        for (op, line) in &ops[start..end] {
            let mark = match op {
                Op::Keep => ' ',
                Op::Remove => '-',
                Op::Add => '+',
            };
            out += &format!("{mark}{line}\n");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::unified;

    #[test]
    fn a_change_is_one_hunk_with_its_context() {
        let old = "a\nb\nc\nd\ne\nf\ng\nh\n";
        let new = "a\nb\nc\nd\nE\nf\ng\nh\n";
        assert_eq!(
            unified("x.vf", old, new),
            "--- x.vf\n+++ x.vf (formatted)\n@@ -2,7 +2,7 @@\n b\n c\n d\n-e\n+E\n f\n g\n h\n"
        );
        assert_eq!(unified("x.vf", old, old), "");
    }

    #[test]
    fn far_apart_changes_are_separate_hunks_and_lines_may_split() {
        let old: String = (0..20).map(|i| format!("{i}\n")).collect();
        let new = old.replace("2\n", "2a\n2b\n").replace("17\n", "");
        let d = unified("y.vf", &old, &new);
        assert_eq!(d.matches("@@ ").count(), 2, "{d}");
        assert!(
            d.contains("@@ -1,6 +1,7 @@\n 0\n 1\n-2\n+2a\n+2b\n 3\n 4\n 5\n"),
            "{d}"
        );
        assert!(d.contains("-17\n"), "{d}");
    }
}
