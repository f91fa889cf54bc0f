//! The §3.3 driver: the frame-doubling ladder from the linear blend (or a single level
//! from ARAP or a given start), its safeguards, and the [`Solution`] with its report;
//! also [`baseline`], a baseline path scored under the same functional.

use super::lbfgs::FirstOrderSettings;
use super::newton::NewtonSettings;
use super::objective::Objective;
use super::ordering;
use super::scale::{MorphScale, Units};
use super::{
    budget, continuation, gradient, lbfgs, newton, prolong, retime, timegrid, Init, IterInfo, LevelReport, Method,
    SolveReport, StopReason,
};
use crate::baseline::arap::arap_path;
use crate::clock::now_ms;
use crate::element::{area_of, ElementKind};
use crate::energy::{
    path_energy, step_energies, step_energies_or_inf, FreeMap, Functional, HessianPattern, StepEnergy,
};
use crate::error::MorphError;
use crate::path::{
    apply_centroid_gauge, fixed_coordinates, frame_count, insert_midpoints, linear_path, resample, Path,
};
use crate::problem::{check_steps, Problem};

/// The result of a solve or a baseline: the path, its energy in the Eq. 8 convention and
/// the per-step energies, and how it was obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub path: Path,
    /// U = Σᵢ Uⁱ (Eq. 8, no ½).
    pub energy: f64,
    /// Uⁱ for i = 1..n_frames−1 (length n_frames − 1).
    pub step_energy: Vec<f64>,
    pub report: SolveReport,
}

/// Options for [`solve`].
#[derive(Clone, Debug)]
pub struct SolveOptions {
    pub method: Method,
    pub init: Init,
    /// Steps per key segment; `None` uses the problem's.
    pub steps: Option<usize>,
    pub newton: NewtonSettings,
    pub first_order: FirstOrderSettings,
    /// A start path with all frames at the final step count (a warm start); its key
    /// frames and pinned nodes are set to the problem's, a moved key's change blended
    /// into its segments. Overrides `init`.
    pub start: Option<Path>,
    /// The step energy; `None` uses the problem's.
    pub energy: Option<StepEnergy>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            method: Method::Newton,
            init: Init::Linear,
            steps: None,
            newton: NewtonSettings::default(),
            first_order: FirstOrderSettings::default(),
            start: None,
            energy: None,
        }
    }
}

/// Progress of a solve, reported per iteration, and once more when a level ends with
/// that level's optimum in `level_path` (frame centroids in the reported gauge), so a
/// viewer can show the coarse path while the finer levels run.
#[derive(Clone, Copy, Debug)]
pub struct Progress<'a> {
    /// Index of the current level and the number of levels planned.
    pub level: usize,
    pub n_levels: usize,
    pub steps: usize,
    pub frames: usize,
    pub iteration: usize,
    pub energy: f64,
    pub gradient_norm: f64,
    /// The level's optimum, on the extra report at the end of a level; else `None`.
    pub level_path: Option<&'a Path>,
}

/// The step counts of the ladder towards `target` steps: 2, 4, 8, … up to the largest
/// power of two ≤ target, then `target` itself if it is not a power of two.
pub fn ladder(target: usize) -> Vec<usize> {
    if target <= 2 {
        return vec![target];
    }
    let mut out = Vec::new();
    let mut s = 2;
    while s <= target {
        out.push(s);
        s *= 2;
    }
    if *out.last().unwrap() != target {
        out.push(target);
    }
    out
}

/// Frames held fixed: the keys, and every frame of a segment whose two keys are equal.
/// Such a segment's optimum is the key itself (U = 0), and the Hessian is singular there
/// (rotating a resting frame costs only to fourth order), so it is not left to Newton.
fn fixed_frames(keys: &[Vec<f64>], steps: usize) -> Vec<bool> {
    (0..frame_count(keys.len(), steps)).map(|f| f % steps == 0 || keys[f / steps] == keys[f / steps + 1]).collect()
}

/// A caller's start path with its key frames and pinned nodes set to the problem's
/// (non-finite coordinates are replaced by the linear blend's). Where a key moved since
/// the start was solved (an editor drag), each segment's frames take the linear blend of
/// its two keys' corrections, so the start stays smooth in time rather than jumping at
/// the key; if that folds an element, the keys alone are reset. With the start's U where
/// the spread start was checked (`None` for the keys-only reset, which is not).
fn given_start(problem: &Problem, f: Functional, start: &Path, steps: usize) -> (Path, Option<f64>) {
    let nd = problem.mesh.node_dofs();
    let linear = linear_path(&problem.keys, steps, nd);
    let mut path = start.clone();
    for (c, l) in path.coords.iter_mut().zip(&linear.coords) {
        if !c.is_finite() {
            *c = *l;
        }
    }
    let reset = |path: &mut Path| {
        for fr in 0..path.n_frames {
            if fr % steps == 0 {
                path.frame_mut(fr).copy_from_slice(linear.frame(fr));
            }
            for &a in &problem.pins {
                let (x, l) = (path.frame_mut(fr), linear.frame(fr));
                x[nd * a..nd * (a + 1)].copy_from_slice(&l[nd * a..nd * (a + 1)]);
            }
        }
    };
    let mut spread = path.clone();
    let corrections: Vec<Vec<f64>> = (0..problem.keys.len())
        .map(|k| linear.frame(k * steps).iter().zip(path.frame(k * steps)).map(|(l, c)| l - c).collect())
        .collect();
    for fr in 0..spread.n_frames {
        let (k, j) = (fr / steps, fr % steps);
        if j == 0 {
            continue;
        }
        let t = j as f64 / steps as f64;
        for (i, x) in spread.frame_mut(fr).iter_mut().enumerate() {
            *x += (1.0 - t) * corrections[k][i] + t * corrections[k + 1][i];
        }
    }
    reset(&mut spread);
    if let Some(e) = path_energy(&problem.mesh, f, &spread.coords, spread.n_frames) {
        return (spread, Some(e));
    }
    reset(&mut path);
    (path, None)
}

/// Put the frames of equal-key segments exactly at their key (see [`fixed_frames`]).
fn rest_equal_segments(path: &mut Path, keys: &[Vec<f64>], steps: usize) {
    for k in 0..keys.len() - 1 {
        if keys[k] == keys[k + 1] {
            for f in k * steps..(k + 1) * steps {
                path.frame_mut(f).copy_from_slice(&keys[k]);
            }
        }
    }
}

/// Minimise the path energy of `problem` (§3.3): the linear ladder or an ARAP start, with
/// the chosen method. `progress` is called every iteration; returning false cancels.
/// With the linear ladder, two safeguards switch to the ARAP start and say so in the
/// report's notes: a level whose start path is degenerate (a 180° rotation passes through
/// a point), and a ladder optimum above the ARAP path's energy (a worse local minimum).
///
/// The solve runs on the problem in units of its own size and stiffness ([`Units`]):
/// coordinates and E are divided by the powers of two nearest key 0's bounding-box
/// diagonal and E, which is exact in floating point, so a bar drawn at 1e-100 or with
/// E = 1e100 takes the same iterations as at size 1; everything reported is in the
/// problem's units.
///
/// A warm start that continues a drag (it is the last warm solve's optimum) starts from
/// the extrapolation of the drag's last two optima instead, where that has the lower
/// energy ([`continuation`]).
pub fn solve(
    problem: &Problem,
    opts: &SolveOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Solution, MorphError> {
    let Some(start) = &opts.start else { return solve_problem(problem, opts, progress) };
    let predicted = continuation::predict(&problem.keys, start).filter(|p| lower_start(problem, opts, p, start));
    let result = match predicted {
        Some(p) => solve_problem(problem, &SolveOptions { start: Some(p), ..opts.clone() }, progress),
        None => solve_problem(problem, opts, progress),
    };
    if let Ok(sol) = result.as_ref() {
        if sol.report.converged {
            continuation::remember(&problem.keys, start, &sol.path);
        }
    }
    result
}

/// Whether the warm start `a` has a lower path energy than `b` once either is made a
/// start of `problem` ([`given_start`]); false if they do not fit the problem.
fn lower_start(problem: &Problem, opts: &SolveOptions, a: &Path, b: &Path) -> bool {
    let steps = opts.steps.unwrap_or(problem.steps);
    let fits = |p: &Path| p.n_nodes == problem.mesh.n_nodes && p.n_frames == frame_count(problem.keys.len(), steps);
    if !fits(a) || !fits(b) || problem.keys.len() < 2 || steps == 0 {
        return false;
    }
    let mesh = &problem.mesh;
    let f = Functional::new(&problem.material, mesh.kind, opts.energy.unwrap_or(problem.energy));
    let energy = |p: &Path| match given_start(problem, f, p, steps) {
        (_, Some(e)) => Some(e),
        (s, None) => path_energy(mesh, f, &s.coords, s.n_frames),
    };
    match (energy(a), energy(b)) {
        (Some(ea), Some(eb)) => ea <= eb,
        (Some(_), None) => true,
        _ => false,
    }
}

/// [`solve`] without the drag's continuation.
fn solve_problem(
    problem: &Problem,
    opts: &SolveOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Solution, MorphError> {
    let rested;
    let problem = match resting_nodes(problem) {
        rest if rest.is_empty() => problem,
        rest => {
            let mut p = problem.clone();
            p.pins.extend(rest);
            p.pins.sort_unstable();
            p.pins.dedup();
            rested = p;
            &rested
        }
    };
    let units = Units::of(problem);
    if units.is_identity() {
        return solve_in_units(problem, opts, &units, progress);
    }
    let scaled = units.problem(problem);
    let mut opts = opts.clone();
    if let Some(start) = &mut opts.start {
        units.to_internal(start);
    }
    let mut shown = None;
    let mut cb = |p: &Progress| {
        let level_path = p.level_path.map(|lp| {
            let mut q = lp.clone();
            units.to_problem(&mut q);
            &*shown.insert(q)
        });
        progress(&Progress {
            energy: p.energy * units.energy,
            gradient_norm: p.gradient_norm * units.gradient,
            level_path,
            ..*p
        })
    };
    let mut sol = solve_in_units(&scaled, &opts, &units, &mut cb)?;
    units.to_problem(&mut sol.path);
    sol.energy *= units.energy;
    sol.step_energy.iter_mut().for_each(|e| *e *= units.energy);
    for l in &mut sol.report.levels {
        l.energy *= units.energy;
        l.gradient_norm *= units.gradient;
    }
    Ok(sol)
}

/// The nodes of each connected component that sits still, the same in every key. Its
/// energy does not couple to the rest of the mesh, so its optimum is to stay at rest
/// (U = 0); [`solve`] pins these nodes (a pinned node moves on the straight line between
/// its key positions, here not at all), since Newton cannot converge on a resting frame,
/// whose Hessian is singular (turning it costs only to fourth order).
pub fn resting_nodes(problem: &Problem) -> Vec<usize> {
    let nd = problem.mesh.node_dofs();
    let (label, count) = problem.mesh.components();
    let mut moves = vec![false; count];
    for k in problem.keys.windows(2) {
        for (a, &c) in label.iter().enumerate() {
            moves[c] |= k[0][nd * a..nd * (a + 1)] != k[1][nd * a..nd * (a + 1)];
        }
    }
    // A mesh that does not move at all is left to the equal-keys rule of the ladder.
    if !moves.iter().any(|&m| m) {
        return Vec::new();
    }
    (0..problem.mesh.n_nodes).filter(|&a| !moves[label[a]]).collect()
}

/// [`solve`] on a problem already in its [`Units`] (`units` only formats the notes).
fn solve_in_units(
    problem: &Problem,
    opts: &SolveOptions,
    units: &Units,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Solution, MorphError> {
    let t0 = now_ms();
    let steps = opts.steps.unwrap_or(problem.steps);
    check_steps(problem.keys.len(), problem.mesh.n_nodes, steps)?;
    let planned;
    let opts = match (opts.method == Method::Newton).then(|| work_plan(problem, steps)).transpose()?.flatten() {
        Some(from) => {
            planned =
                SolveOptions { newton: NewtonSettings { time_grid_from_steps: from, ..opts.newton }, ..opts.clone() };
            &planned
        }
        None => opts,
    };
    let mesh = &problem.mesh;
    let plane = mesh.kind == ElementKind::Plane;
    let step = opts.energy.unwrap_or(problem.energy);
    let f = Functional::new(&problem.material, mesh.kind, step);
    let fixed = fixed_coordinates(mesh, &problem.pins);
    let mut notes = Vec::new();
    let mut init = opts.init;
    if init == Init::Arap && !plane {
        return Err(MorphError::BadOption("the ARAP start is for 2D meshes; use the linear start".into()));
    }
    if let Some(start) = &opts.start {
        init = Init::Given;
        if start.n_nodes != mesh.n_nodes || start.n_frames != frame_count(problem.keys.len(), steps) {
            return Err(MorphError::BadOption(format!(
                "the start path has {} frames of {} nodes; this problem needs {} of {}",
                start.n_frames,
                start.n_nodes,
                frame_count(problem.keys.len(), steps),
                mesh.n_nodes
            )));
        }
    }
    let (levels, path) = match (&opts.start, init) {
        (Some(start), _) => (vec![steps], given_start(problem, f, start, steps).0),
        (None, Init::Arap) => (vec![steps], arap_path(mesh, &problem.keys, steps, &problem.pins)),
        (None, _) => (ladder(steps), linear_path(&problem.keys, ladder(steps)[0], mesh.node_dofs())),
    };
    let n_levels = levels.len();
    // With Newton, a ladder level that does not converge means the ladder is stuck
    // (nearly collapsed frames); stop it there rather than grind through the rest, and
    // solve from ARAP (2D only: a shell's ladder runs on to the final step count).
    let stop_early = init == Init::Linear && opts.method == Method::Newton && plane;
    let mut first_used = 0;
    let (mut path, mut reports, stalled) =
        match run_levels(problem, opts, &levels, path, &fixed, (0, n_levels, stop_early), progress) {
            Err(MorphError::NoValidStart(why)) if init != Init::Arap && plane => {
                notes.push(format!("{why}; started from ARAP instead"));
                init = Init::Arap;
                let start = arap_path(mesh, &problem.keys, steps, &problem.pins);
                run_levels(problem, opts, &[steps], start, &fixed, (0, 1, false), progress)?
            }
            r => r?,
        };
    if init == Init::Linear && plane {
        // No optimum lies above a known path: if the ladder stalled, or ended above the
        // ARAP path's energy (a worse local minimum, as near-180° turns give), solve again
        // from ARAP at the final step count and keep the lower.
        let arap = arap_path(mesh, &problem.keys, steps, &problem.pins);
        let u_ladder = match stalled {
            false => path_energy(mesh, f, &path.coords, path.n_frames).unwrap_or(f64::INFINITY),
            true => f64::INFINITY,
        };
        if let Some(u_arap) = path_energy(mesh, f, &arap.coords, arap.n_frames) {
            if u_arap < u_ladder * (1.0 - 1e-9) {
                let at = reports.len();
                let (p2, r2, _) = run_levels(problem, opts, &[steps], arap, &fixed, (at, at + 1, false), progress)?;
                reports.extend(r2);
                let u2 = path_energy(mesh, f, &p2.coords, p2.n_frames).unwrap_or(f64::INFINITY);
                let (shown_ladder, shown_arap, shown2) =
                    (u_ladder * units.energy, u_arap * units.energy, u2 * units.energy);
                notes.push(if stalled {
                    format!(
                        "the ladder from the linear blend stalled at {} steps; solved from ARAP: U = {shown2:.6e}",
                        reports[at - 1].steps
                    )
                } else {
                    format!(
                        "the ladder from the linear blend ended at U = {shown_ladder:.6e}, above the ARAP path's \
                         {shown_arap:.6e} (a worse local minimum); solved again from ARAP: U = {shown2:.6e}"
                    )
                });
                if u2 < u_ladder {
                    path = p2;
                    init = Init::Arap;
                    first_used = at;
                }
            }
        }
    }
    apply_centroid_gauge(mesh, &mut path, &problem.keys, steps, &problem.pins);
    let step_energy = step_energies_or_inf(mesh, f, &path.coords, path.n_frames);
    // Converged: every level that led to the returned path passed its test.
    let levels_converged = reports[first_used..].iter().all(|r| r.stop.is_success());
    // No false success: every reported number finite and every frame valid (a step's
    // energy is finite only when its reference frame has no collapsed or inverted element).
    let finite = step_energy.iter().all(|e| e.is_finite())
        && reports[first_used..].iter().all(|r| r.energy.is_finite() && r.gradient_norm.is_finite());
    if !levels_converged {
        notes.push("some level did not reach its convergence test; the path is the best found".into());
    }
    if !finite {
        notes.push(
            "the path has a collapsed or inverted frame, or a non-finite energy or gradient norm: it is not a valid \
             morph"
                .into(),
        );
    }
    let converged = levels_converged && finite;
    if let Some(l) = reports[first_used..].iter().rev().find(|r| r.stop == StopReason::Stationary) {
        notes.push(format!(
            "at {} steps the solve stopped where U is stationary but not convex (a saddle or a flat valley): \
             first-order optimal, but lower paths may exist nearby",
            l.steps
        ));
    }
    let smoothness = crate::metrics::smoothness(mesh, &path, problem.keys.len());
    let detour = crate::metrics::detour(mesh, &path, problem.keys.len());
    if step == StepEnergy::Paper {
        notes.extend(crate::metrics::paper_notes(&smoothness, &detour));
    }
    let areas = crate::metrics::element_areas(mesh, &path);
    let smallest_area_ratio = crate::metrics::smallest_area_ratio(&areas, mesh.quads.len());
    notes.extend(crate::metrics::collapse_note(&areas, mesh.quads.len(), problem.keys.len()));
    let report = SolveReport {
        method: opts.method,
        init,
        energy: step,
        levels: reports,
        converged,
        total_ms: now_ms() - t0,
        smoothness,
        detour,
        smallest_area_ratio: smallest_area_ratio.0,
        notes,
    };
    Ok(Solution { energy: step_energy.iter().sum(), step_energy, path, report })
}

/// Run the levels `levels` (steps per segment) from `path`, each started from the previous
/// optimum (midpoints inserted when the steps double, else resampled). The triple is
/// (index of the first level, total levels) for progress reports, and `stop_early`: then a
/// level that does not converge ends the run; the flag returned says so.
fn run_levels(
    problem: &Problem,
    opts: &SolveOptions,
    levels: &[usize],
    mut path: Path,
    fixed: &[usize],
    (first, n_levels, stop_early): (usize, usize, bool),
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<(Path, Vec<LevelReport>, bool), MorphError> {
    let mesh = &problem.mesh;
    let n_keys = problem.keys.len();
    let f = Functional::new(&problem.material, mesh.kind, opts.energy.unwrap_or(problem.energy));
    let scale = MorphScale::of(problem);
    let mut reports = Vec::new();
    // An absolute floor for the Newton decrement, for paths whose optimum has U ≈ 0: the
    // energy of a strain of 1e-11 over the source's area.
    let mut newton_settings = opts.newton;
    let mut ek = vec![0.0; mesh.kind.element_dofs()];
    let area0: f64 = (0..mesh.quads.len())
        .map(|q| {
            mesh.gather(&problem.keys[0], q, &mut ek);
            area_of(mesh.kind, &ek)
        })
        .sum();
    newton_settings.atol = newton_settings.atol.max(1e-22 * problem.material.young * area0);
    // A warm start (an editor drag) depends on the solve before it anyway: it may start
    // from that solve's last factor too.
    newton_settings.kept_factor |= opts.start.is_some();
    // Its steps are mostly CG preconditioned by an earlier path's factor, which single
    // precision serves as well at half the memory traffic.
    if opts.start.is_some() {
        newton_settings.single_precision_flops =
            newton_settings.single_precision_flops.min(newton::WARM_SINGLE_PRECISION_FLOPS);
    }
    // The optimum one level below, for the extrapolated start (the keys below 2 steps).
    let below = levels[0].is_multiple_of(2).then(|| linear_path(&problem.keys, levels[0] / 2, mesh.node_dofs()));
    let mut prolongation = prolong::Prolongation::new(below);
    for (li, &s) in levels.iter().enumerate() {
        let tl = now_ms();
        if s >= newton_settings.time_grid_from_steps {
            newton_settings.time_grid_flops_ratio = 0.0;
        }
        if path.n_frames != frame_count(n_keys, s) {
            // Doubling: the extrapolated start where it is a valid path and not far above
            // the cubic midpoints' energy (it is often a little above, yet much nearer the
            // optimum), else the cubic midpoints; either can fold a nearly collapsed
            // element, and the straight midpoint cannot fold what its neighbours do not.
            let doubled = li > 0 && s == 2 * levels[li - 1];
            let energy = |p: &Path| path_energy(mesh, f, &p.coords, p.n_frames);
            let cubic = doubled.then(|| insert_midpoints(&path, n_keys)).and_then(|p| energy(&p).map(|e| (e, p)));
            let richardson = doubled.then(|| prolongation.extrapolate(&path, n_keys)).flatten();
            let richardson = richardson.and_then(|p| energy(&p).map(|e| (e, p)));
            let next = match (richardson, cubic) {
                (Some(r), Some(c)) if r.0 <= prolong::ENERGY_GUARD * c.0 => r.1,
                (Some(r), None) => r.1,
                (_, Some(c)) => c.1,
                (None, None) => resample(&path, n_keys, s),
            };
            path = next;
        }
        if step_energies(mesh, f, &path.coords, path.n_frames).is_none() {
            return Err(MorphError::NoValidStart(format!(
                "the start path at {s} steps has a collapsed or inverted element"
            )));
        }
        rest_equal_segments(&mut path, &problem.keys, s);
        let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), path.n_frames, &fixed_frames(&problem.keys, s), fixed);
        let frames = path.n_frames;
        let mut obj = Objective::new(mesh, f, frames, &fm, std::mem::take(&mut path.coords));
        (obj.zero_energy, obj.zero_gradient) = (scale.zero_energy(), scale.zero_gradient());
        obj.threads = opts.newton.threads;
        let mut stats = newton::NewtonStats::default();
        let mut user_cancelled = false;
        let mut cb = |it: &IterInfo| {
            let go = progress(&Progress {
                level: first + li,
                n_levels,
                steps: s,
                frames,
                iteration: it.iteration,
                energy: it.energy,
                gradient_norm: it.gradient_norm,
                level_path: None,
            });
            user_cancelled |= !go;
            go
        };
        let pattern = (opts.method == Method::Newton).then(|| HessianPattern::new(mesh, frames, &fm));
        let mut retimed = 0;
        let outcome = match (opts.method, &pattern) {
            (Method::Newton, Some(pattern)) => {
                // A doubled level's start, re-timed where it is uneven in time; Newton
                // starts from the re-timing's last assembly.
                let mut assembled = None;
                if li > 0 {
                    retimed = retime::retime_keeping(&mut obj, pattern, s, &problem.pins, &mut assembled)
                        .map_or(0, |r| r.iterations);
                }
                newton::minimize(&mut obj, pattern, &newton_settings, &mut stats, &mut cb, assembled)
            }
            (Method::Lbfgs, _) => lbfgs::minimize(&mut obj, &opts.first_order, &mut cb),
            _ => gradient::minimize(&mut obj, &opts.first_order, &mut cb),
        };
        let Some(outcome) = outcome else {
            return Err(if user_cancelled { MorphError::Cancelled } else { failure(&mut obj, pattern.as_ref(), s) });
        };
        path.coords = obj.coords;
        if stats.time_grid {
            // A level with more frames needs at least as many flops per frame (fill grows
            // with the frame count), so it takes the time grid too: skip its analysis.
            newton_settings.time_grid_flops_ratio = 0.0;
        }
        // Where this level's start needed damping, the next one's likely does too.
        newton_settings.first_damping = stats.first_damping / 10.0;
        if stats.ordering.is_some_and(|o| ordering::ladder_keeps_time_major(o, s)) {
            newton_settings.time_major_only = true;
        }
        reports.push(LevelReport {
            steps: s,
            frames,
            iterations: outcome.iterations,
            factorizations: stats.factorizations,
            cg_iterations: stats.cg_iterations,
            retime_iterations: retimed,
            energy: outcome.energy,
            gradient_norm: outcome.gradient_norm,
            time_ms: now_ms() - tl,
            stop: outcome.stop,
        });
        let mut shown = path.clone();
        apply_centroid_gauge(mesh, &mut shown, &problem.keys, s, &problem.pins);
        let done = Progress {
            level: first + li,
            n_levels,
            steps: s,
            frames,
            iteration: outcome.iterations,
            energy: outcome.energy,
            gradient_norm: outcome.gradient_norm,
            level_path: Some(&shown),
        };
        if !progress(&done) {
            return Err(MorphError::Cancelled);
        }
        if stop_early && !outcome.stop.is_success() {
            return Ok((path, reports, true));
        }
    }
    Ok((path, reports, false))
}

/// Newton's factor at `steps` per key segment, estimated as [`budget`] describes:
/// (unknowns, entries, bytes).
pub fn work_estimate(problem: &Problem, steps: usize) -> Result<(usize, f64, f64), MorphError> {
    let mesh = &problem.mesh;
    let fixed = fixed_coordinates(mesh, &problem.pins);
    let free_frames = |s: usize| fixed_frames(&problem.keys, s).iter().filter(|&&f| !f).count();
    let per_frame = mesh.node_dofs() * mesh.n_nodes - fixed.len();
    let unknowns = free_frames(steps) * per_frame;
    let banded = unknowns as f64 * 4.0 * per_frame as f64;
    let bytes = |entries: f64| (unknowns, entries, entries * budget::BYTES_PER_ENTRY);
    if banded * budget::BYTES_PER_ENTRY <= budget::MAX_FACTOR_BYTES {
        return Ok(bytes(banded));
    }
    // The finest ladder level small enough to analyse (the final one when it is).
    let levels = ladder(steps);
    let probe = levels.iter().rev().copied().find(|&s| free_frames(s) * per_frame <= budget::PROBE_UNKNOWNS);
    let probe = probe.unwrap_or(levels[0]);
    let frames = frame_count(problem.keys.len(), probe);
    let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), frames, &fixed_frames(&problem.keys, probe), &fixed);
    let entries = budget::factor_entries(&HessianPattern::new(mesh, frames, &fm)).ok_or_else(|| {
        MorphError::FactorizationFailed(format!("the symbolic analysis at {probe} steps per key segment failed"))
    })?;
    let ratio = free_frames(steps) as f64 / free_frames(probe).max(1) as f64;
    Ok(bytes(entries as f64 * ratio * ratio))
}

/// Check Newton's memory at `steps` before any work: `Ok(None)` when its direct factor
/// fits in [`budget::MAX_FACTOR_BYTES`]; else `Ok(Some(s))`, the ladder level from which
/// the levels must solve by multigrid in time (the first whose direct factor would not
/// fit), when the time grid fits at `steps` ([`budget::time_grid_bytes`]); else
/// `WorkTooLarge` with both estimates.
pub fn work_plan(problem: &Problem, steps: usize) -> Result<Option<usize>, MorphError> {
    let (unknowns, entries, bytes) = work_estimate(problem, steps)?;
    if bytes <= budget::MAX_FACTOR_BYTES {
        return Ok(None);
    }
    let grid = time_grid_estimate(problem, steps);
    let gib = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
    match grid {
        Some(grid) if grid <= budget::MAX_FACTOR_BYTES => {
            let mut from = steps;
            for &s in ladder(steps).iter().rev().skip(1) {
                if work_estimate(problem, s)?.2 <= budget::MAX_FACTOR_BYTES {
                    break;
                }
                from = s;
            }
            Ok(Some(from))
        }
        _ => Err(MorphError::WorkTooLarge(format!(
            "{unknowns} unknowns at {steps} steps per key segment: Newton's sparse factor would hold about \
             {entries:.3e} entries ({:.1} GiB) and multigrid in time about {:.1} GiB, the limit is {:.1} GiB; \
             use fewer steps or a coarser mesh",
            gib(bytes),
            gib(grid.unwrap_or(f64::INFINITY)),
            gib(budget::MAX_FACTOR_BYTES)
        ))),
    }
}

/// [`budget::time_grid_bytes`] at `steps`, from the pattern of one segment at 3 steps
/// (two free frames: the columns of one with its coupling to the next, and of one
/// without), so that the estimate costs no more than a frame's analysis; `None` if that
/// analysis fails.
pub fn time_grid_estimate(problem: &Problem, steps: usize) -> Option<f64> {
    let mesh = &problem.mesh;
    let fixed = fixed_coordinates(mesh, &problem.pins);
    let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), 4, &[true, false, false, true], &fixed);
    let pattern = HessianPattern::new(mesh, 4, &fm);
    let pf = fm.per_frame;
    let (coupled, last) = (pattern.col_ptr[pf] as f64, (pattern.col_ptr[2 * pf] - pattern.col_ptr[pf]) as f64);
    let blocks = timegrid::block_factor_entries(pf, &pattern.col_ptr, &pattern.row_idx)?;
    // Free frames in runs between fixed ones: each run's last frame has no coupling.
    let (mut free, mut values, mut run) = (0, 0.0, 0usize);
    for fixed_frame in fixed_frames(&problem.keys, steps).into_iter().chain([true]) {
        if fixed_frame {
            if run > 0 {
                values += (run - 1) as f64 * coupled + last;
            }
            run = 0;
        } else {
            (free, run) = (free + 1, run + 1);
        }
    }
    Some(budget::time_grid_bytes(free * pf, free, values, blocks))
}

/// Why an optimiser stopped without a result when the caller did not cancel: U, ∇U or
/// (Newton, `pattern`) the Hessian undefined at its last point (`UndefinedEnergy`), else
/// Newton's factorisation could not be set up (`FactorizationFailed`, its only other
/// failure).
fn failure(obj: &mut Objective, pattern: Option<&HessianPattern>, steps: usize) -> MorphError {
    let x = obj.unknowns();
    let mut g = vec![0.0; x.len()];
    let undefined = |what: &str| {
        MorphError::UndefinedEnergy(format!(
            "at {steps} steps per key segment, {what} is NaN or infinite (an element collapsed, or its numbers \
             overflowed or underflowed: coordinates very large or very small?)"
        ))
    };
    if obj.gradient(&x, &mut g).is_none() {
        return undefined("U or its gradient");
    }
    if let Some(p) = pattern {
        let mut values = vec![0.0; p.row_idx.len()];
        if obj.hessian(p, &x, &mut g, &mut values).is_none() {
            return undefined("the Hessian of U");
        }
    }
    MorphError::FactorizationFailed(format!(
        "at {steps} steps per key segment, with {} unknowns: the sparse Cholesky factorisation could not be set up \
         (out of memory?)",
        x.len()
    ))
}

/// A baseline path (linear blend or ARAP) with its energy under the same functional.
pub fn baseline(problem: &Problem, which: Init, steps: Option<usize>) -> Result<Solution, MorphError> {
    let t0 = now_ms();
    let steps = steps.unwrap_or(problem.steps);
    check_steps(problem.keys.len(), problem.mesh.n_nodes, steps)?;
    let mut path = match which {
        Init::Linear => linear_path(&problem.keys, steps, problem.mesh.node_dofs()),
        Init::Arap if problem.mesh.kind != ElementKind::Plane => {
            return Err(MorphError::BadOption("the ARAP baseline is for 2D meshes".into()))
        }
        Init::Arap => arap_path(&problem.mesh, &problem.keys, steps, &problem.pins),
        Init::Given => return Err(MorphError::BadOption("baselines are 'linear' or 'arap'".into())),
    };
    if which == Init::Arap {
        apply_centroid_gauge(&problem.mesh, &mut path, &problem.keys, steps, &problem.pins);
    }
    let step = problem.energy;
    let f = Functional::new(&problem.material, problem.mesh.kind, step);
    let mut notes = Vec::new();
    let step_energy = step_energies_or_inf(&problem.mesh, f, &path.coords, path.n_frames);
    let finite = step_energy.iter().all(|e| e.is_finite());
    if !finite {
        notes.push("a frame has a collapsed or inverted element: its energy is infinite".into());
    }
    let energy = step_energy.iter().sum();
    let smoothness = crate::metrics::smoothness(&problem.mesh, &path, problem.keys.len());
    let detour = crate::metrics::detour(&problem.mesh, &path, problem.keys.len());
    let (areas, nq) = (crate::metrics::element_areas(&problem.mesh, &path), problem.mesh.quads.len());
    let smallest = crate::metrics::smallest_area_ratio(&areas, nq);
    notes.extend(crate::metrics::collapse_note(&areas, nq, problem.keys.len()));
    let report = SolveReport {
        method: Method::Newton,
        init: which,
        energy: step,
        levels: Vec::new(),
        // A baseline is not optimised: "converged" says only that it is a valid path.
        converged: finite,
        total_ms: now_ms() - t0,
        smoothness,
        detour,
        smallest_area_ratio: smallest.0,
        notes,
    };
    Ok(Solution { path, energy, step_energy, report })
}
