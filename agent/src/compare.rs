//! `agent compare`: competition runs for every hand × grasp source × scene, summarised as one
//! table (Markdown, CSV, JSON) and one plot (SVG).
//!
//! Every cell plays the same scene instances: run k of every cell uses seed S + k. A cell's
//! success rate is over object attempts: the objects (balls, shelf objects, the single object)
//! of all its runs that ended scored (placed in the destination, or lifted), with a 95 % Wilson
//! score interval. Everything that can be checked before the first run (hands, planners, grasp
//! databases, scenes, the output directory) is checked first, so that a typo fails in a second
//! rather than after an hour of runs.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use serde::Serialize;

use crate::compete::{
    HandlingCounts, RunParams, RunReport, RunSetup, grasp_source, open_db_for, run_competition,
};
use crate::error::{AgentError, Result};
use crate::hand_model::{HandModel, RollingJoints};
use crate::hands::HandRequest;
use crate::planning::PlannerChoice;
use crate::scene::{SceneFile, Task};
use crate::world::SimConfig;

/// The normal quantile of a two-sided 95 % interval.
pub const Z95: f64 = 1.959964;

#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    /// Hand plugins to compare, comma-separated (see `agent hands`).
    #[arg(long, value_delimiter = ',', required = true)]
    pub hands: Vec<String>,
    /// Grasp sources, comma-separated: `top` (a top grasp over each object), a planner plugin
    /// (mvbb, topdown, normals; see `agent planners`), `db` (the hand's --db, falling back to
    /// `top`) or `db:PLANNER` (the hand's --db, falling back to PLANNER).
    #[arg(long, value_delimiter = ',', default_value = "top")]
    pub planners: Vec<String>,
    /// Scenes, comma-separated: built-ins (balls, shelf, single) or scene files.
    #[arg(long, value_delimiter = ',', default_value = "balls,shelf,single")]
    pub scenes: Vec<String>,
    /// Runs per cell; run k of every cell uses seed S + k.
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
    /// The first seed S.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (created): compare.md, compare.csv, compare.json, compare.svg.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the scenes' object set (a dataset directory, or `builtin`).
    #[arg(long, value_name = "DIR")]
    pub objects: Option<String>,
    /// Shelf scenes: after the grasp attempts, push the objects left on the shelf off its open
    /// side toward the box (as `agent compete --push-leftovers`).
    #[arg(long = "push-leftovers")]
    pub push_leftovers: bool,
    /// Grasp database of a hand, as HAND=FILE (built with `agent db build` for that hand);
    /// repeatable, also for one hand (its databases' grasps in the order given, as `agent
    /// compete --db A --db B`). Used by the `db` and `db:PLANNER` grasp sources.
    #[arg(long, value_name = "HAND=FILE")]
    pub db: Vec<String>,
    /// Write one MCAP log per run into this directory.
    #[arg(long = "log-dir", value_name = "DIR")]
    pub log_dir: Option<PathBuf>,
    /// Print the JSON table to stdout (instead of the Markdown table).
    #[arg(long)]
    pub json: bool,
    /// Extra directory (or file) to search for plugins (hands and planners); repeatable.
    #[arg(long = "hand-path", alias = "plugin-path", value_name = "DIR")]
    pub hand_path: Vec<PathBuf>,
    /// Physics substep, s.
    #[arg(long, default_value_t = 0.001)]
    pub substep: f64,
    /// Control step, s.
    #[arg(long = "control-step", default_value_t = 0.01)]
    pub control_step: f64,
    /// Rolling-contact joints: `merged` or `exact` (see `agent trial --help`).
    #[arg(long = "rolling-joints", default_value = "merged")]
    pub rolling_joints: RollingJoints,
}

/// The 95 % (or any `z`) Wilson score interval of `successes` out of `trials`; `None` for no
/// trials.
pub fn wilson_interval(successes: usize, trials: usize, z: f64) -> Option<(f64, f64)> {
    if trials == 0 {
        return None;
    }
    let n = trials as f64;
    let p = successes.min(trials) as f64 / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The sample standard deviation; `None` for fewer than two values.
fn sample_sd(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let m = mean(values)?;
    let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    Some((ss / (values.len() - 1) as f64).sqrt())
}

/// One run of a cell, as the JSON table keeps it.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    pub seed: u64,
    pub score: f64,
    pub objects: usize,
    pub scored: usize,
    /// Times to grasp of the objects that were grasped, s.
    pub times_to_grasp_s: Vec<f64>,
    /// How the agent's turns with the objects ended.
    pub handling: HandlingCounts,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub unstable: bool,
    pub failure: Option<String>,
    pub log: Option<PathBuf>,
}

impl RunRecord {
    pub fn of(report: &RunReport) -> RunRecord {
        RunRecord {
            seed: report.seed,
            score: report.score,
            objects: report.objects.len(),
            scored: report.objects.iter().filter(|o| o.scored()).count(),
            times_to_grasp_s: report
                .objects
                .iter()
                .filter_map(|o| o.time_to_grasp_s)
                .collect(),
            handling: HandlingCounts::of(report.objects.iter().map(|o| o.handling)),
            sim_time_s: report.sim_time_s,
            wall_time_s: report.wall_time_s,
            unstable: report.unstable,
            failure: report.failure.clone(),
            log: report.log.clone(),
        }
    }
}

/// A run that ended with an error instead of a report.
#[derive(Clone, Debug, Serialize)]
pub struct RunError {
    pub seed: u64,
    pub error: String,
}

/// One row of the table: a hand, a grasp source and a scene over all runs.
#[derive(Clone, Debug, Serialize)]
pub struct CellSummary {
    pub hand: String,
    pub planner: String,
    pub scene: String,
    pub task: Task,
    /// Runs that produced a report.
    pub runs: usize,
    /// Runs that ended with an error (not counted anywhere else).
    pub errors: usize,
    /// Object attempts: the objects of all runs.
    pub objects: usize,
    /// Objects scored (placed in the destination, or lifted).
    pub successes: usize,
    pub success_rate: Option<f64>,
    /// 95 % Wilson interval of the success rate.
    pub ci_low: Option<f64>,
    pub ci_high: Option<f64>,
    pub mean_score: Option<f64>,
    /// Sample standard deviation of the run scores (two runs or more).
    pub sd_score: Option<f64>,
    /// Objects that were grasped (left their support), whether or not they then scored.
    pub grasped: usize,
    /// Mean time from an object's first attempt to it leaving its support, over grasped
    /// objects, simulated s.
    pub mean_time_to_grasp_s: Option<f64>,
    pub mean_sim_time_s: Option<f64>,
    pub mean_wall_time_s: Option<f64>,
    /// Real-time factor: simulated time over wall time, all runs together.
    pub rtf: Option<f64>,
    pub unstable_runs: usize,
    /// How the agent's turns with the objects of all runs ended.
    pub handling: HandlingCounts,
    pub per_run: Vec<RunRecord>,
    pub run_errors: Vec<RunError>,
}

impl CellSummary {
    pub fn new(
        hand: &str,
        planner: &str,
        scene: &str,
        task: Task,
        per_run: Vec<RunRecord>,
        run_errors: Vec<RunError>,
    ) -> CellSummary {
        let objects: usize = per_run.iter().map(|r| r.objects).sum();
        let successes: usize = per_run.iter().map(|r| r.scored).sum();
        let ci = wilson_interval(successes, objects, Z95);
        let scores: Vec<f64> = per_run.iter().map(|r| r.score).collect();
        let times: Vec<f64> = per_run
            .iter()
            .flat_map(|r| r.times_to_grasp_s.iter().copied())
            .collect();
        let sims: Vec<f64> = per_run.iter().map(|r| r.sim_time_s).collect();
        let walls: Vec<f64> = per_run.iter().map(|r| r.wall_time_s).collect();
        let wall_total: f64 = walls.iter().sum();
        CellSummary {
            hand: hand.to_string(),
            planner: planner.to_string(),
            scene: scene.to_string(),
            task,
            runs: per_run.len(),
            errors: run_errors.len(),
            objects,
            successes,
            success_rate: (objects > 0).then(|| successes as f64 / objects as f64),
            ci_low: ci.map(|c| c.0),
            ci_high: ci.map(|c| c.1),
            mean_score: mean(&scores),
            sd_score: sample_sd(&scores),
            grasped: times.len(),
            mean_time_to_grasp_s: mean(&times),
            mean_sim_time_s: mean(&sims),
            mean_wall_time_s: mean(&walls),
            rtf: (!per_run.is_empty() && wall_total > 0.0)
                .then(|| sims.iter().sum::<f64>() / wall_total),
            unstable_runs: per_run.iter().filter(|r| r.unstable).count(),
            handling: per_run
                .iter()
                .fold(HandlingCounts::default(), |sum, r| sum.sum(&r.handling)),
            per_run,
            run_errors,
        }
    }
}

/// The whole comparison, as compare.json holds it.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub hands: Vec<String>,
    pub planners: Vec<String>,
    pub scenes: Vec<String>,
    pub runs: usize,
    /// Run k of every cell used seed `seed + k`.
    pub seed: u64,
    /// The normal quantile of the intervals.
    pub z: f64,
    pub agent_version: String,
    pub command_line: String,
    pub cells: Vec<CellSummary>,
}

/// "3 runs per cell (seeds 1–3)".
fn runs_and_seeds(c: &Comparison) -> String {
    if c.runs == 1 {
        format!("1 run per cell (seed {})", c.seed)
    } else {
        format!(
            "{} runs per cell (seeds {}–{})",
            c.runs,
            c.seed,
            c.seed + c.runs.saturating_sub(1) as u64
        )
    }
}

fn percent(v: f64) -> String {
    format!("{:.0} %", 100.0 * v)
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "–".to_string(), f)
}

/// Markdown cells must not break the table.
fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The Markdown table with a short key.
pub fn render_markdown(c: &Comparison) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# agent compare\n");
    let _ = writeln!(
        md,
        "{}, every cell on the same scene instances.\n",
        runs_and_seeds(c)
    );
    let _ = writeln!(
        md,
        "| hand | planner | scene | runs | success | 95 % CI | score | time to grasp | wall time | RTF |"
    );
    let _ = writeln!(md, "|---|---|---|--:|--:|:-:|--:|--:|--:|--:|");
    for cell in &c.cells {
        let mut runs = cell.runs.to_string();
        if cell.unstable_runs > 0 {
            let _ = write!(runs, " ({} unstable)", cell.unstable_runs);
        }
        if cell.errors > 0 {
            let _ = write!(runs, " (+{} failed)", cell.errors);
        }
        let success = opt(cell.success_rate, |r| {
            format!("{} ({}/{})", percent(r), cell.successes, cell.objects)
        });
        let ci = match (cell.ci_low, cell.ci_high) {
            (Some(lo), Some(hi)) => format!("{:.0}–{:.0} %", 100.0 * lo, 100.0 * hi),
            _ => "–".into(),
        };
        let score = match (cell.mean_score, cell.sd_score) {
            (Some(m), Some(sd)) => format!("{m:+.2} ± {sd:.2}"),
            (Some(m), None) => format!("{m:+.2}"),
            _ => "–".into(),
        };
        let ttg = opt(cell.mean_time_to_grasp_s, |t| {
            format!("{t:.1} s (n = {})", cell.grasped)
        });
        let wall = opt(cell.mean_wall_time_s, |t| format!("{t:.1} s"));
        let rtf = opt(cell.rtf, |r| format!("{r:.1}×"));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {runs} | {success} | {ci} | {score} | {ttg} | {wall} | {rtf} |",
            md_escape(&cell.hand),
            md_escape(&cell.planner),
            md_escape(&cell.scene),
        );
    }
    let _ = writeln!(
        md,
        "\n*success*: objects scored (balls or shelf objects in the destination box, the single \
         object lifted) over all objects of all runs; *95 % CI*: Wilson score interval of that \
         proportion; *score*: mean run score ± sample standard deviation; *time to grasp*: mean \
         simulated time from an object's first attempt to it leaving its support, over the n \
         grasped objects; *wall time*: mean wall time of a run; *RTF*: simulated over wall time; *runs*: runs \
         played (unstable: the physics failed and the run was scored where it stopped; failed: \
         the run ended with an error and is left out)."
    );
    md
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_num(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// The CSV header of [`render_csv`].
pub const CSV_HEADER: &str = "hand,planner,scene,task,runs,errors,objects,successes,success_rate,ci_low,ci_high,mean_score,sd_score,grasped,mean_time_to_grasp_s,mean_sim_time_s,mean_wall_time_s,rtf,unstable_runs,lifted,pushed,not_lifted,moved_away,no_usable_grasp,left_start,not_reached";

/// One header line and one line per cell; missing values are empty.
pub fn render_csv(c: &Comparison) -> String {
    let mut csv = String::new();
    let _ = writeln!(csv, "{CSV_HEADER}");
    for cell in &c.cells {
        let task = serde_json::to_value(cell.task)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let mut fields = vec![
            csv_field(&cell.hand),
            csv_field(&cell.planner),
            csv_field(&cell.scene),
            task,
            cell.runs.to_string(),
            cell.errors.to_string(),
            cell.objects.to_string(),
            cell.successes.to_string(),
            csv_num(cell.success_rate),
            csv_num(cell.ci_low),
            csv_num(cell.ci_high),
            csv_num(cell.mean_score),
            csv_num(cell.sd_score),
            cell.grasped.to_string(),
            csv_num(cell.mean_time_to_grasp_s),
            csv_num(cell.mean_sim_time_s),
            csv_num(cell.mean_wall_time_s),
            csv_num(cell.rtf),
            cell.unstable_runs.to_string(),
        ];
        fields.extend(cell.handling.values().iter().map(|n| n.to_string()));
        let _ = writeln!(csv, "{}", fields.join(","));
    }
    csv
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Okabe–Ito colours (distinguishable with colour-vision deficiencies), one per grasp source.
const PALETTE: [&str; 8] = [
    "#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000",
];

/// Rough width of a label in the plot's sans-serif font, px.
fn text_width(s: &str, size: f64) -> f64 {
    s.chars().count() as f64 * size * 0.6
}

/// Grouped horizontal bars of the success rate with Wilson whiskers: one panel per scene, one
/// group per hand, one bar per grasp source (colour, see the legend).
pub fn render_svg(c: &Comparison) -> String {
    const FONT: f64 = 12.0;
    const BAR: f64 = 16.0;
    const BAR_STEP: f64 = 20.0;
    const GROUP_PAD: f64 = 10.0;
    const PLOT_W: f64 = 240.0;
    const LABEL_PAD: f64 = 48.0;
    const PANEL_GAP: f64 = 20.0;
    const TOP: f64 = 104.0;
    let cell = |h: &str, p: &str, s: &str| {
        c.cells
            .iter()
            .find(|x| x.hand == h && x.planner == p && x.scene == s)
    };
    let left = 20.0
        + c.hands
            .iter()
            .map(|h| text_width(h, FONT))
            .fold(40.0, f64::max);
    let group_h = c.planners.len().max(1) as f64 * BAR_STEP + 2.0 * GROUP_PAD;
    let plot_h = c.hands.len().max(1) as f64 * group_h;
    let panel_w = PLOT_W + LABEL_PAD;
    let n_panels = c.scenes.len().max(1) as f64;
    let legend_w: f64 = c
        .planners
        .iter()
        .map(|p| 30.0 + text_width(p, FONT))
        .sum::<f64>()
        + 60.0;
    let width = (left + n_panels * panel_w + (n_panels - 1.0) * PANEL_GAP + 20.0)
        .max(left + legend_w)
        .max(560.0)
        .ceil();
    let height = (TOP + plot_h + 60.0).ceil();
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="{FONT}">"#
    );
    let _ = writeln!(
        svg,
        "<title>Success rate per hand, grasp source and scene</title>"
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="20" y="24" font-size="16" font-weight="bold">Success rate: objects scored / objects attempted</text>"#
    );
    let _ = writeln!(
        svg,
        r##"<text x="20" y="44" fill="#555">{}; bars: success rate; whiskers: 95 % Wilson interval; labels: scored/objects</text>"##,
        runs_and_seeds(c)
    );
    // Legend: one swatch per grasp source.
    let mut x = 20.0;
    let _ = writeln!(
        svg,
        r#"<text x="{x}" y="68" font-weight="bold">grasps:</text>"#
    );
    x += 60.0;
    for (i, p) in c.planners.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let _ = writeln!(
            svg,
            r#"<rect x="{x}" y="57" width="14" height="14" fill="{colour}"/><text x="{}" y="68">{}</text>"#,
            x + 19.0,
            xml_escape(p)
        );
        x += 30.0 + text_width(p, FONT);
    }
    let axis_y = TOP + plot_h;
    // Hand labels, once, left of the first panel, centred on their groups.
    for (hi, hand) in c.hands.iter().enumerate() {
        let y = TOP + hi as f64 * group_h + group_h / 2.0 + FONT / 3.0;
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{y:.1}" text-anchor="end" font-weight="bold">{}</text>"#,
            left - 10.0,
            xml_escape(hand)
        );
    }
    for (si, scene) in c.scenes.iter().enumerate() {
        let x0 = left + si as f64 * (panel_w + PANEL_GAP);
        let sx = |v: f64| x0 + v.clamp(0.0, 1.0) * PLOT_W;
        let task = c
            .cells
            .iter()
            .find(|x| &x.scene == scene)
            .and_then(|x| serde_json::to_value(x.task).ok())
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            svg,
            r#"<g class="panel" data-scene="{}">"#,
            xml_escape(scene)
        );
        // The task, when the scene's name does not say it.
        let task = if task.is_empty() || task == *scene {
            String::new()
        } else {
            format!(
                r##"<tspan dx="5" font-weight="normal" fill="#555">({})</tspan>"##,
                xml_escape(&task)
            )
        };
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{}" text-anchor="middle" font-size="14" font-weight="bold">{}{task}</text>"#,
            x0 + PLOT_W / 2.0,
            TOP - 12.0,
            xml_escape(scene),
        );
        // Alternate group shading, grid lines and tick labels.
        for hi in (0..c.hands.len()).filter(|h| h % 2 == 1) {
            let _ = writeln!(
                svg,
                r##"<rect x="{x0}" y="{:.1}" width="{PLOT_W}" height="{group_h:.1}" fill="#f3f3f3"/>"##,
                TOP + hi as f64 * group_h
            );
        }
        for tick in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let tx = sx(tick);
            let _ = writeln!(
                svg,
                r##"<line x1="{tx:.1}" y1="{TOP}" x2="{tx:.1}" y2="{axis_y:.1}" stroke="{}" stroke-width="1"/>"##,
                if tick == 0.0 { "#333" } else { "#ddd" }
            );
            let _ = writeln!(
                svg,
                r##"<text x="{tx:.1}" y="{:.1}" text-anchor="middle" fill="#333">{:.0}</text>"##,
                axis_y + 16.0,
                100.0 * tick
            );
        }
        let _ = writeln!(
            svg,
            r##"<line x1="{x0}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}" stroke="#333"/>"##,
            x0 + PLOT_W
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">success rate (%)</text>"#,
            x0 + PLOT_W / 2.0,
            axis_y + 36.0
        );
        for (hi, hand) in c.hands.iter().enumerate() {
            for (pi, planner) in c.planners.iter().enumerate() {
                let colour = PALETTE[pi % PALETTE.len()];
                let y = TOP + hi as f64 * group_h + GROUP_PAD + pi as f64 * BAR_STEP;
                let mid = y + BAR / 2.0;
                let Some(cs) = cell(hand, planner, scene) else {
                    continue;
                };
                let tooltip = format!(
                    "{hand} × {planner} × {scene}: {}",
                    opt(cs.success_rate, |r| format!(
                        "{} ({}/{}), 95 % CI {}–{}",
                        percent(r),
                        cs.successes,
                        cs.objects,
                        percent(cs.ci_low.unwrap_or(0.0)),
                        percent(cs.ci_high.unwrap_or(1.0))
                    ))
                );
                let _ = writeln!(svg, "<g><title>{}</title>", xml_escape(&tooltip));
                match (cs.success_rate, cs.ci_low, cs.ci_high) {
                    (Some(rate), Some(lo), Some(hi_)) => {
                        let _ = writeln!(
                            svg,
                            r#"<rect x="{x0}" y="{y:.1}" width="{:.1}" height="{BAR}" fill="{colour}" fill-opacity="0.85"/>"#,
                            // A sliver at 0 % keeps the row's colour visible.
                            (sx(rate) - x0).max(3.0)
                        );
                        let (a, b) = (sx(lo), sx(hi_));
                        let _ = writeln!(
                            svg,
                            r##"<path d="M{a:.1},{mid:.1}H{b:.1}M{a:.1},{:.1}V{:.1}M{b:.1},{:.1}V{:.1}" stroke="#222" stroke-width="1.5" fill="none"/>"##,
                            mid - 5.0,
                            mid + 5.0,
                            mid - 5.0,
                            mid + 5.0
                        );
                        let _ = writeln!(
                            svg,
                            r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#333">{}/{}</text>"##,
                            b + 4.0,
                            mid + 3.5,
                            cs.successes,
                            cs.objects
                        );
                    }
                    _ => {
                        let _ = writeln!(
                            svg,
                            r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#a00">no runs completed</text>"##,
                            x0 + 4.0,
                            mid + 3.5
                        );
                    }
                }
                let _ = writeln!(svg, "</g>");
            }
        }
        let _ = writeln!(svg, "</g>");
    }
    let _ = writeln!(svg, "</svg>");
    svg
}

/// What a `--planners` entry means: the fallback source and whether the database comes first.
fn split_planner(entry: &str) -> (&str, bool) {
    match entry {
        "db" => ("top", true),
        _ => match entry.strip_prefix("db:") {
            Some(fallback) => (fallback, true),
            None => (entry, false),
        },
    }
}

fn no_duplicates(option: &str, values: &[String]) -> Result<()> {
    for (i, v) in values.iter().enumerate() {
        if v.trim().is_empty() {
            return Err(AgentError::invalid(option, "empty entry"));
        }
        if values[..i].contains(v) {
            return Err(AgentError::invalid(
                option,
                format!("'{v}' is listed twice"),
            ));
        }
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| AgentError::Io {
        path: dir.to_path_buf(),
        source: e,
    })
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| AgentError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// A file-name-safe version of a label.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The runs of one cell: their records and the runs that ended with an error.
type CellRuns = (Vec<RunRecord>, Vec<RunError>);

/// Collision shapes of a hand in its grasp frame.
type HandShapes = Vec<(nalgebra::Isometry3<f64>, grasp_geometry::CollisionShape)>;

struct HandEntry {
    label: String,
    request: HandRequest,
    databases: Vec<PathBuf>,
}

struct SceneEntry {
    label: String,
    file: SceneFile,
    source: String,
}

/// `agent compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode> {
    // Everything is checked before the first run.
    if args.runs == 0 {
        return Err(AgentError::invalid("--runs", "must be at least 1"));
    }
    no_duplicates("--hands", &args.hands)?;
    no_duplicates("--planners", &args.planners)?;
    no_duplicates("--scenes", &args.scenes)?;
    let sim = SimConfig {
        substep: args.substep,
        control_step: args.control_step,
        ..SimConfig::default()
    };
    sim.validate()
        .map_err(|e| AgentError::invalid("simulation settings", e))?;

    let mut dbs: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for entry in &args.db {
        let (hand, file) = entry
            .split_once('=')
            .ok_or_else(|| AgentError::invalid("--db", format!("'{entry}': expected HAND=FILE")))?;
        if !args.hands.iter().any(|h| h == hand) {
            return Err(AgentError::invalid(
                "--db",
                format!("'{hand}' is not one of --hands ({})", args.hands.join(", ")),
            ));
        }
        dbs.entry(hand.to_string())
            .or_default()
            .push(PathBuf::from(file));
    }
    let uses_db = args.planners.iter().any(|p| split_planner(p).1);
    if !uses_db && !dbs.is_empty() {
        eprintln!("warning: --db is only used by the `db` and `db:PLANNER` grasp sources");
    }

    let mut hands = Vec::new();
    for name in &args.hands {
        let request = HandRequest {
            plugin_dirs: args.hand_path.clone(),
            ..HandRequest::named(name)
        };
        let emulator = request.create()?;
        let model = HandModel::from_description_with(
            hand_api::HandEmulator::description(emulator.as_ref()),
            args.rolling_joints,
        )?;
        let databases = dbs.get(name).cloned().unwrap_or_default();
        for path in &databases {
            open_db_for(path, &model.description.name)?;
        }
        if databases.is_empty() && uses_db {
            return Err(AgentError::invalid(
                "--db",
                format!("the `db` grasp source needs --db {name}=FILE"),
            ));
        }
        hands.push(HandEntry {
            label: name.clone(),
            request,
            databases,
        });
    }

    for entry in &args.planners {
        let (planner, _) = split_planner(entry);
        if planner != "top" {
            PlannerChoice {
                name: planner.to_string(),
                plugin_dirs: args.hand_path.clone(),
                config: serde_json::Map::new(),
            }
            .create()?;
        }
    }

    let mut scenes: Vec<SceneEntry> = Vec::new();
    for name in &args.scenes {
        let (mut file, source) = SceneFile::load(name).map_err(|e| match e {
            AgentError::Invalid { what, reason } if what == "--scene" => {
                AgentError::invalid("--scenes", reason)
            }
            e => e,
        })?;
        if let (Some(set), Some(objects)) = (&args.objects, file.objects.as_mut()) {
            objects.set = set.clone();
            objects.names = None;
        }
        // Placing the objects checks the object set too.
        file.instantiate(&source, args.seed)?;
        let label = if scenes.iter().any(|s| s.label == file.name) {
            name.clone()
        } else {
            file.name.clone()
        };
        scenes.push(SceneEntry {
            label,
            file,
            source,
        });
    }

    if args.push_leftovers && scenes.iter().all(|s| s.file.shelf.is_none()) {
        eprintln!("{}", crate::compete::PUSH_WITHOUT_SHELF);
    }
    create_dir(&args.out)?;
    if let Some(dir) = &args.log_dir {
        create_dir(dir)?;
    }

    // The runs: every scene instance once, played by every hand and grasp source.
    let total = scenes.len() * args.runs * hands.len() * args.planners.len();
    let mut done = 0;
    // Each hand's closed shape for pushing, taken by its first run that pushes.
    let mut closed_hands: Vec<Option<HandShapes>> = vec![None; hands.len()];
    // Per (scene, hand, grasp source) index: the reports and the errors.
    let mut records: BTreeMap<(usize, usize, usize), CellRuns> = BTreeMap::new();
    for (si, scene) in scenes.iter().enumerate() {
        for k in 0..args.runs {
            let seed = args.seed + k as u64;
            let instance = scene.file.instantiate(&scene.source, seed)?;
            for (hi, hand) in hands.iter().enumerate() {
                for (pi, entry) in args.planners.iter().enumerate() {
                    done += 1;
                    let log = args.log_dir.as_ref().map(|d| {
                        d.join(format!(
                            "{}-{}-{}-seed{seed}.mcap",
                            file_part(&scene.label),
                            file_part(&hand.label),
                            file_part(entry)
                        ))
                    });
                    let result = play_one(
                        hand,
                        &mut closed_hands[hi],
                        entry,
                        &args.hand_path,
                        instance.clone(),
                        RunParams {
                            seed,
                            push_leftovers: args.push_leftovers,
                            ..RunParams::default()
                        },
                        &sim,
                        args.rolling_joints,
                        log,
                    );
                    let slot = records.entry((si, hi, pi)).or_default();
                    let prefix = format!(
                        "[{done}/{total}] {} × {entry} × {} seed {seed}:",
                        hand.label, scene.label
                    );
                    match result {
                        Ok(report) => {
                            let r = RunRecord::of(&report);
                            eprintln!(
                                "{prefix} score {:+.1}, {}/{} objects ({:.1} s simulated in {:.1} s){}",
                                r.score,
                                r.scored,
                                r.objects,
                                r.sim_time_s,
                                r.wall_time_s,
                                r.failure
                                    .as_deref()
                                    .map(|f| format!(" [{f}]"))
                                    .unwrap_or_default()
                            );
                            slot.0.push(r);
                        }
                        Err(e) => {
                            eprintln!("{prefix} error: {e}");
                            slot.1.push(RunError {
                                seed,
                                error: e.to_string(),
                            });
                        }
                    }
                }
            }
        }
    }

    let mut cells = Vec::new();
    for (si, scene) in scenes.iter().enumerate() {
        for (hi, hand) in hands.iter().enumerate() {
            for (pi, planner) in args.planners.iter().enumerate() {
                let (per_run, errors) = records.remove(&(si, hi, pi)).unwrap_or_default();
                cells.push(CellSummary::new(
                    &hand.label,
                    planner,
                    &scene.label,
                    scene.file.task,
                    per_run,
                    errors,
                ));
            }
        }
    }
    let failed: usize = cells.iter().map(|c: &CellSummary| c.errors).sum();
    if failed > 0 {
        eprintln!(
            "warning: {failed} run{} ended with an error and {} left out of the table (see run_errors in compare.json)",
            if failed == 1 { "" } else { "s" },
            if failed == 1 { "is" } else { "are" }
        );
    }
    let comparison = Comparison {
        hands: hands.iter().map(|h| h.label.clone()).collect(),
        planners: args.planners.clone(),
        scenes: scenes.iter().map(|s| s.label.clone()).collect(),
        runs: args.runs,
        seed: args.seed,
        z: Z95,
        agent_version: env!("CARGO_PKG_VERSION").to_string(),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        cells,
    };
    let md = render_markdown(&comparison);
    let json = serde_json::to_string_pretty(&comparison).expect("serialisable");
    let files = [
        ("compare.md", md.clone()),
        ("compare.csv", render_csv(&comparison)),
        ("compare.json", json.clone()),
        ("compare.svg", render_svg(&comparison)),
    ];
    for (name, text) in &files {
        write_file(&args.out.join(name), text)?;
    }
    let mut stdout = std::io::stdout().lock();
    let text = if args.json {
        serde_json::to_string(&comparison).expect("serialisable")
    } else {
        format!(
            "{md}\nwrote {}",
            files
                .iter()
                .map(|(n, _)| args.out.join(n).display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    {
        use std::io::Write;
        // A closed pipe (`agent compare ... | head`) is not an error: the files are written.
        let _ = writeln!(stdout, "{text}").and_then(|()| stdout.flush());
    }
    Ok(ExitCode::SUCCESS)
}

#[allow(clippy::too_many_arguments)]
fn play_one(
    hand: &HandEntry,
    closed_hand: &mut Option<HandShapes>,
    entry: &str,
    plugin_dirs: &[PathBuf],
    instance: crate::scene::SceneInstance,
    params: RunParams,
    sim: &SimConfig,
    rolling: RollingJoints,
    log: Option<PathBuf>,
) -> Result<RunReport> {
    let emulator = hand.request.create()?;
    let model = HandModel::from_description_with(
        hand_api::HandEmulator::description(emulator.as_ref()),
        rolling,
    )?;
    let (planner, with_db) = split_planner(entry);
    let databases = if with_db {
        hand.databases.as_slice()
    } else {
        &[]
    };
    let in_shelf = instance.file.shelf.is_some();
    let mut grasps = grasp_source(
        planner,
        plugin_dirs,
        &model,
        in_shelf,
        params.seed,
        databases,
    )?;
    let closed_hand = if params.push_leftovers && in_shelf {
        if closed_hand.is_none() {
            let emulator = hand.request.create()?;
            *closed_hand = Some(crate::compete::closed_hand_shapes(emulator, rolling, sim)?);
        }
        closed_hand.clone()
    } else {
        None
    };
    run_competition(RunSetup {
        scene: instance,
        hand: emulator,
        grasps: grasps.as_mut(),
        params,
        sim: sim.clone(),
        rolling,
        log,
        closed_hand,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 5e-5
    }

    #[test]
    fn wilson_interval_matches_known_values() {
        for (k, n, lo, hi) in [
            (0, 10, 0.0, 0.2775),
            (5, 10, 0.2366, 0.7634),
            (10, 10, 0.7225, 1.0),
            (1, 10, 0.0179, 0.4042),
            (81, 263, 0.2553, 0.3662),
        ] {
            let (a, b) = wilson_interval(k, n, Z95).unwrap();
            assert!(close(a, lo) && close(b, hi), "{k}/{n}: [{a}, {b}]");
        }
        assert_eq!(wilson_interval(0, 0, Z95), None);
        // The interval narrows with more trials and always holds the estimate.
        let (a, b) = wilson_interval(50, 100, Z95).unwrap();
        assert!(a > 0.2366 && b < 0.7634 && a < 0.5 && b > 0.5);
    }

    #[test]
    fn sd_needs_two_values() {
        assert_eq!(sample_sd(&[1.0]), None);
        assert!(close(sample_sd(&[1.0, 3.0]).unwrap(), 2f64.sqrt()));
    }

    fn record(score: f64, objects: usize, scored: usize, times: &[f64]) -> RunRecord {
        RunRecord {
            seed: 1,
            score,
            objects,
            scored,
            times_to_grasp_s: times.to_vec(),
            handling: HandlingCounts {
                lifted: scored,
                not_lifted: objects - scored,
                ..HandlingCounts::default()
            },
            sim_time_s: 20.0,
            wall_time_s: 2.0,
            unstable: false,
            failure: None,
            log: None,
        }
    }

    fn sample() -> Comparison {
        let cells = vec![
            CellSummary::new(
                "softhand",
                "top",
                "balls",
                Task::Balls,
                vec![
                    record(3.0, 10, 3, &[4.0, 6.0, 5.0]),
                    record(2.0, 10, 2, &[5.0, 5.0]),
                ],
                vec![],
            ),
            CellSummary::new(
                "softhand",
                "mvbb, tuned",
                "balls",
                Task::Balls,
                vec![],
                vec![RunError {
                    seed: 1,
                    error: "planner fault".into(),
                }],
            ),
            CellSummary::new(
                "reflex",
                "top",
                "balls",
                Task::Balls,
                vec![RunRecord {
                    unstable: true,
                    ..record(0.0, 10, 0, &[])
                }],
                vec![],
            ),
            CellSummary::new(
                "reflex",
                "mvbb, tuned",
                "balls",
                Task::Balls,
                vec![record(10.0, 10, 10, &[3.0])],
                vec![],
            ),
        ];
        Comparison {
            hands: vec!["softhand".into(), "reflex".into()],
            planners: vec!["top".into(), "mvbb, tuned".into()],
            scenes: vec!["balls".into()],
            runs: 2,
            seed: 7,
            z: Z95,
            agent_version: "test".into(),
            command_line: "agent compare".into(),
            cells,
        }
    }

    #[test]
    fn a_cell_summarises_its_runs() {
        let c = sample();
        let cell = &c.cells[0];
        assert_eq!((cell.runs, cell.objects, cell.successes), (2, 20, 5));
        assert!(close(cell.success_rate.unwrap(), 0.25));
        let (lo, hi) = wilson_interval(5, 20, Z95).unwrap();
        assert_eq!((cell.ci_low, cell.ci_high), (Some(lo), Some(hi)));
        assert!(close(cell.mean_score.unwrap(), 2.5));
        assert!(close(cell.sd_score.unwrap(), 0.5f64.sqrt()));
        assert_eq!(cell.grasped, 5);
        assert!(close(cell.mean_time_to_grasp_s.unwrap(), 5.0));
        assert!(close(cell.rtf.unwrap(), 10.0));
        let failed = &c.cells[1];
        assert_eq!((failed.runs, failed.errors, failed.objects), (0, 1, 0));
        assert_eq!(failed.success_rate, None);
        assert_eq!(failed.mean_score, None);
    }

    #[test]
    fn markdown_table_has_a_row_per_cell() {
        let md = render_markdown(&sample());
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
        assert_eq!(rows.len(), 2 + 4, "{md}");
        assert!(rows[0].contains("| hand | planner | scene | runs | success | 95 % CI |"));
        assert_eq!(
            rows[2],
            "| softhand | top | balls | 2 | 25 % (5/20) | 11–47 % | +2.50 ± 0.71 | 5.0 s (n = 5) | 2.0 s | 10.0× |"
        );
        assert_eq!(
            rows[3],
            "| softhand | mvbb, tuned | balls | 0 (+1 failed) | – | – | – | – | – | – |"
        );
        assert!(
            rows[4].starts_with("| reflex | top | balls | 1 (1 unstable) | 0 % (0/10) | 0–28 % |")
        );
        assert_eq!(
            rows[5],
            "| reflex | mvbb, tuned | balls | 1 | 100 % (10/10) | 72–100 % | +10.00 | 3.0 s (n = 1) | 2.0 s | 10.0× |"
        );
        assert!(md.contains("seeds 7–8"));
        // Every row has the header's number of columns.
        let columns = rows[0].matches('|').count();
        assert!(rows.iter().all(|r| r.matches('|').count() == columns));
    }

    #[test]
    fn csv_has_a_header_and_a_line_per_cell() {
        let csv = render_csv(&sample());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0], CSV_HEADER);
        let columns = CSV_HEADER.split(',').count();
        assert_eq!(lines[1].split(',').count(), columns);
        assert!(lines[1].starts_with("softhand,top,balls,balls,2,0,20,5,0.250000,"));
        // The handling counts summed over the cell's runs, last.
        assert!(CSV_HEADER.ends_with(
            ",lifted,pushed,not_lifted,moved_away,no_usable_grasp,left_start,not_reached"
        ));
        assert!(lines[1].ends_with(",5,0,15,0,0,0,0"), "{}", lines[1]);
        // A label with a comma is quoted; missing values are empty.
        assert!(lines[2].starts_with("softhand,\"mvbb, tuned\",balls,balls,0,1,0,0,,,,"));
    }

    /// Checks that every tag is closed in order (a well-formedness check without a parser).
    fn balanced(xml: &str) -> bool {
        let mut stack: Vec<String> = Vec::new();
        let mut rest = xml;
        while let Some(start) = rest.find('<') {
            let Some(end) = rest[start..].find('>') else {
                return false;
            };
            let tag = &rest[start + 1..start + end];
            rest = &rest[start + end + 1..];
            if let Some(name) = tag.strip_prefix('/') {
                if stack.pop().as_deref() != Some(name.trim()) {
                    return false;
                }
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().unwrap_or("");
                stack.push(name.to_string());
            }
        }
        stack.is_empty()
    }

    #[test]
    fn svg_plot_is_well_formed_and_labelled() {
        let svg = render_svg(&sample());
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(balanced(&svg), "{svg}");
        for label in [
            "softhand",
            "reflex",
            "mvbb, tuned",
            "success rate (%)",
            "balls",
            "5/20",
            "10/10",
            "no runs completed",
        ] {
            assert!(svg.contains(label), "{label}");
        }
        // One bar per cell with data, plus the legend swatches.
        assert_eq!(svg.matches("fill-opacity=\"0.85\"").count(), 3);
        assert_eq!(xml_escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn planner_entries() {
        assert_eq!(split_planner("top"), ("top", false));
        assert_eq!(split_planner("mvbb"), ("mvbb", false));
        assert_eq!(split_planner("db"), ("top", true));
        assert_eq!(split_planner("db:mvbb"), ("mvbb", true));
    }
}
