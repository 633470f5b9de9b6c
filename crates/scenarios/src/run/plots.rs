//! The plots of a uniform-weathering run (paper figs. 7-9).

use std::path::Path;

use super::recession::OnsetPicture;
use super::{RunError, Summary};
use crate::limit_analysis::FailureStep;
use crate::output::{BLACK, FieldPlot, LinePlot, Series, Style, staircase, write_figure};

/// Writes the run's plots:
///
/// - `retreat.svg` (fig. 8): the staircase of c/(γH) against CR/H, with the limit-analysis
///   sequence when the scene has the benchmark;
/// - `profile.svg` (fig. 9): the cliff's outline after the last failure, with the
///   limit-analysis profile after as many failures;
/// - `onset-1.svg` (fig. 7): the plastic shear strain increment of the first failure's
///   failing state (the collapse mechanism's shear strain when no admissible state existed),
///   the failed mass marked.
///
/// `reference` is the limit-analysis sequence and the scene's initial crest x (the limit
/// analysis's cliff faces +x with its crest at x = 0; the scene's faces −x). Each plot is also
/// written as PNG if `png`.
pub(super) fn recession_plots(
    out: &Path,
    summary: &Summary,
    outline: &[[f64; 2]],
    reference: Option<(&[FailureStep], f64)>,
    onsets: &[OnsetPicture],
    png: bool,
) -> Result<(), RunError> {
    let Some(rec) = &summary.recession else {
        return Ok(());
    };
    let failures = summary.failures.as_deref().unwrap_or(&[]);

    // Fig. 8.
    let run: Vec<[f64; 2]> = failures
        .iter()
        .filter_map(|f| f.crest_retreat_ratio.map(|r| [f.cohesion_ratio, r]))
        .collect();
    let c0 = rec.initial_cohesion / (rec.unit_weight * rec.height);
    // Start the staircase at 1.5 times the first failure's level if c0 is far above it, so
    // that the steps are not squeezed against the axis.
    let top = failures
        .first()
        .map_or(c0, |f| c0.min(1.5 * f.cohesion_ratio));
    let mut plot = LinePlot::new(
        format!("{}: crest retreat under uniform weathering", summary.scene),
        "CR/H",
        "c/(γH)",
    )
    .with_series(Series::new(
        "N-PFEM",
        staircase(top, &run),
        Style::LineMarkers,
    ));
    if let Some((seq, _)) = reference {
        let la: Vec<[f64; 2]> = seq
            .iter()
            .map(|s| [s.cohesion_ratio, s.crest_retreat_ratio])
            .collect();
        plot = plot.with_series(
            Series::new(
                "limit analysis (log-spiral, Utili & Crosta 2011a)",
                staircase(top, &la),
                Style::DashedMarkers,
            )
            .with_colour(BLACK),
        );
    }
    write_figure(out.join("retreat.svg"), &plot, png)?;

    // Fig. 9.
    if !outline.is_empty() {
        let mut plot = LinePlot::new(
            format!(
                "{}: the cliff after {} failure{}",
                summary.scene,
                failures.len(),
                if failures.len() == 1 { "" } else { "s" }
            ),
            "x (m)",
            "y (m)",
        )
        .with_series(Series::new("N-PFEM", outline.to_vec(), Style::Line).closed())
        .with_equal_aspect();
        if let Some((seq, crest0)) = reference
            && let Some(step) = seq.get(failures.len().wrapping_sub(1))
        {
            let profile: Vec<[f64; 2]> = step
                .profile
                .vertices()
                .iter()
                .map(|p| [crest0 - p[0], p[1]])
                .collect();
            plot = plot.with_series(
                Series::new("limit analysis", profile, Style::Dashed).with_colour(BLACK),
            );
        }
        write_figure(out.join("profile.svg"), &plot, png)?;
    }

    // Fig. 7.
    if let Some(onset) = onsets.first() {
        let marked: Vec<usize> = (0..onset.failed.len())
            .filter(|&k| onset.failed[k])
            .collect();
        let label = if onset.plastic {
            "plastic shear strain increment"
        } else {
            "shear strain of the collapse mechanism (relative)"
        };
        let plot = FieldPlot::new(
            format!(
                "{}: onset of failure {} (dots: the failed mass)",
                summary.scene, onset.index
            ),
            &onset.position,
            &onset.triangles,
            &onset.field,
        )
        .with_value_label(label)
        .with_marked(&marked);
        let name = format!("onset-{}.svg", onset.index);
        write_figure(out.join(name), &plot, png)?;
    }
    Ok(())
}
