//! Measures of a cliff's profile drawn by points: its crest.

use crate::primitives::Point;

/// The crest of a cliff whose face looks towards −x: among the points that `candidate`
/// accepts and that lie within `tolerance` of the top level `level`, the index of the one
/// furthest towards −x (the lowest index among equals). `None` if no candidate lies on the
/// level.
pub fn crest(
    points: &[Point],
    level: f64,
    tolerance: f64,
    candidate: impl Fn(usize) -> bool,
) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .filter(|&(k, p)| (p[1] - level).abs() <= tolerance && candidate(k))
        .min_by(|a, b| a.1[0].total_cmp(&b.1[0]))
        .map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crest_is_the_leftmost_candidate_on_the_level() {
        let points = [
            [3.0, 10.0],
            [1.0, 10.05],
            [1.0, 9.95],
            [0.5, 9.0],
            [2.0, 10.0],
        ];
        assert_eq!(crest(&points, 10.0, 0.1, |_| true), Some(1));
        assert_eq!(crest(&points, 10.0, 0.1, |k| k != 1), Some(2));
        assert_eq!(crest(&points, 10.0, 0.01, |_| true), Some(4));
        assert_eq!(crest(&points, 10.0, 0.01, |k| k == 3), None);
    }
}
