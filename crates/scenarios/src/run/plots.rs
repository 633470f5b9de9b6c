//! The plots of a uniform-weathering run (paper figs. 7-9).

use std::path::Path;

use super::{RunError, Summary};
use crate::limit_analysis::FailureStep;
use crate::output::{LinePlot, Series, Style, write_svg};

/// The staircase of a failure sequence from (CR/H = 0, c0/(γH)): down to each failure's
/// cohesion, across to its retreat (paper fig. 8). `failures` are (c/(γH), CR/H).
pub fn staircase(start_cohesion_ratio: f64, failures: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut points = vec![[0.0, start_cohesion_ratio]];
    let mut cr = 0.0;
    for &[c, r] in failures {
        points.push([cr, c]);
        points.push([r, c]);
        cr = r;
    }
    points
}

/// Writes `retreat.svg` (fig. 8): CR/H against c/(γH) of the run, with the limit-analysis
/// sequence when the scene has it.
pub(super) fn recession_plots(
    out: &Path,
    summary: &Summary,
    _outline: &[[f64; 2]],
    reference: Option<(&[FailureStep], f64)>,
    _onsets: &[super::recession::OnsetPicture],
) -> Result<(), RunError> {
    let Some(rec) = &summary.recession else {
        return Ok(());
    };
    let failures = summary.failures.as_deref().unwrap_or(&[]);
    let run: Vec<[f64; 2]> = failures
        .iter()
        .filter_map(|f| f.crest_retreat_ratio.map(|r| [f.cohesion_ratio, r]))
        .collect();
    let c0 = rec.initial_cohesion / (rec.unit_weight * rec.height);
    // Start the staircase at the first failure's level if c0 is far above it.
    let top = failures
        .first()
        .map_or(c0, |f| c0.min(1.5 * f.cohesion_ratio));
    let mut plot = LinePlot::new(
        format!("{}: crest retreat under uniform weathering", summary.scene),
        "CR/H",
        "c/(γH)",
    )
    .with_series(Series::new("N-PFEM", staircase(top, &run), Style::Line));
    if let Some((seq, _)) = reference {
        let la: Vec<[f64; 2]> = seq
            .iter()
            .map(|s| [s.cohesion_ratio, s.crest_retreat_ratio])
            .collect();
        plot = plot.with_series(Series::new(
            "limit analysis (log-spiral)",
            staircase(top, &la),
            Style::Dashed,
        ));
    }
    write_svg(out.join("retreat.svg"), &plot)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_staircase_goes_down_then_across() {
        let s = staircase(0.6, &[[0.14, 0.46], [0.06, 0.73]]);
        assert_eq!(
            s,
            vec![[0.0, 0.6], [0.0, 0.14], [0.46, 0.14], [0.46, 0.06], [0.73, 0.06]]
        );
    }
}
