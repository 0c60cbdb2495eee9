//! The report's table rows and closing sections: each printed number of the paper beside what
//! wsmap computes from the paper's own equations, with the difference and its reason.

use super::*;

/// Stage 2: The rows of the model's own numbers (f64 reference, computed here): task heights, the
/// tension extremes, eq. (23)'s positions, the acceleration capability. One function because
/// each row prints numbers computed just above it; split, the numbers would travel far from
/// the sentence that explains them.
/// The model's numbers against the paper's (f64 reference, computed now): the task heights,
/// the tensions over the task and at eq. (23)'s positions, the capability of Fig. 9.
pub(super) fn model_rows(r: &mut Report, n: usize) {
    // 2. Numbers (f64 reference, computed now).
    let mech = Mechanism::default();
    let d = Design {
        k: printed::K,
        ls: printed::LS,
    };
    let req = Requirements::default();
    let (pmin, pmax) = (d.leg_min(&mech), d.leg_max(&mech));
    let h11 = task_height(&mech, &d);
    let h12 = task_height_eq12(&d);
    let ls11 = ls_for_height(&mech, printed::H_CHOSEN);
    let ls12 = printed::H_CHOSEN * 10.0 / (30f64.sqrt() - 1.0);
    let cyl11 = crate::workspace::task::task_cylinder(&mech, &d);
    let cyl25 = Cylinder {
        radius: 2.0 * printed::H_CHOSEN,
        top: pmin,
        bottom: pmin + printed::H_CHOSEN,
    };
    r.row(
        "task height H by eq. (12), L_s = 0.6 m",
        format!("{} = {h12:.4} m", printed::H_EQ12_FORM),
        format!("{h12:.4} m (eq. 12 evaluated)"),
        "0".into(),
        "the closed form reproduced as printed",
    );
    r.row(
        "task height H by eq. (11), L_s = 0.6 \
        m",
        format!("{h12:.4} m (eq. 12 claims to solve eq. 11)"),
        format!("{h11:.4} m"),
        rel(h11, h12),
        &format!(
            "eq. (12) does not follow from eq. (9) and (11): solving (p_min + \
            H)² + 4H² = p_max² exactly gives H = (−p_min + √(5 p_max² − 4 \
            p_min²))/5. Even with S = 0 it gives {:.4} L_s, not {:.4} L_s: \
            the printed closed form is wrong for every S",
            task_height(
                &Mechanism {
                    rod_length: 0.0,
                    ..mech
                },
                &Design { k: 1.0, ls: 1.0 }
            ),
            (30f64.sqrt() - 1.0) / 10.0
        ),
    );
    r.row(
        "task height \
        used",
        format!("{} m", printed::H_CHOSEN),
        format!("{h11:.4} m (eq. 11)"),
        rel(h11, printed::H_CHOSEN),
        "the paper requires H ≥ 0.25 m and then uses H = 0.25 m, which \
            neither eq. (11) nor eq. (12) gives at L_s = 0.6 m",
    );
    r.row(
        "L_s needed for H ≥ 0.25 \
        m",
        format!("{} m", printed::LS_MIN_FOR_H),
        format!("{ls11:.4} m by eq. (11) ({ls12:.4} m by eq. 12)"),
        rel(ls11, printed::LS_MIN_FOR_H),
        "0.56 m follows from the wrong eq. (12); with eq. (11) solved \
            exactly L_s must be larger, so L_s = 0.6 m does not meet the \
            paper's own H ≥ 0.25 m",
    );
    r.row(
        "initial height h = p_min + H (eq. \
        13)",
        format!("{} m", printed::H_INITIAL),
        format!("{:.4} m (H by eq. 11)", pmin + h11),
        rel(pmin + h11, printed::H_INITIAL),
        &format!(
            "h = p_min + 0.25 = {:.4} m: uses the chosen H, not the one of eq. \
            (11) or of eq. (12) (which gives {:.4} m)",
            pmin + printed::H_CHOSEN,
            pmin + h12
        ),
    );
    let model = Model {
        mech,
        d,
        req,
        pmin,
        pmax,
        cyl11,
        cyl25,
        n,
    };
    tension_rows(r, &model);
    accel_rows(r, &model);
}

/// What the rows of [`model_rows`] share: the paper's design and its two task cylinders.
struct Model {
    mech: Mechanism,
    d: Design,
    req: Requirements,
    pmin: f64,
    pmax: f64,
    /// The eq. (11) cylinder and the paper's H = 0.25 m one.
    cyl11: Cylinder,
    cyl25: Cylinder,
    /// Scan points per axis.
    n: usize,
}

impl Model {
    fn ev(&self, p: &Vec3, r: &Requirements) -> PoseEval {
        evaluate(&self.mech, &self.d, r, &Directions::Exact, p)
    }
}

/// T_min and T_max over the task, at eq. (23)'s positions, and where each group's are extreme.
fn tension_rows(r: &mut Report, m: &Model) {
    let Model {
        req,
        pmin,
        pmax,
        cyl11,
        cyl25,
        n,
        ..
    } = *m;
    let ev = |p: &Vec3, r: &Requirements| m.ev(p, r);
    let tmin11 = scan(&cyl11, n, &|p| ev(p, &req).t_min);
    let tmax11 = scan(&cyl11, n, &|p| ev(p, &req).t_max);
    let tmin25 = scan(&cyl25, n, &|p| ev(p, &req).t_min);
    let tmax25 = scan(&cyl25, n, &|p| ev(p, &req).t_max);
    let rim25 = (cyl25.bottom.powi(2) + cyl25.radius.powi(2)).sqrt();
    // Per-group extreme positions (eq. 23) over the H = 0.25 m cylinder.
    let group_min: Vec<Scan> = (0..3)
        .map(|i| scan(&cyl25, n, &|p| ev(p, &req).t_lo[i]))
        .collect();
    let group_max: Vec<Scan> = (0..3)
        .map(|i| scan(&cyl25, n, &|p| ev(p, &req).t_hi[i]))
        .collect();
    let hh = printed::H_CHOSEN;
    let eq23 = [
        ("s_m", Vec3::new(0.0, 0.0, pmin)),
        ("s_n^1", Vec3::new(-1.25 * hh, 0.0, pmin + hh)),
        (
            "s_n^2",
            Vec3::new(1.25 * hh, -1.25 * 2f64.sqrt() * hh, pmin + hh),
        ),
        (
            "s_n^3",
            Vec3::new(1.25 * hh, 1.25 * 2f64.sqrt() * hh, pmin + hh),
        ),
    ];
    r.row(
        "T_min over the task workspace, k = 1300, L_s = 0.6, 5 \
        g",
        format!("{} N (Fig. 7)", printed::T_MIN),
        format!(
            "{:.3} N at {} (eq. 11 cylinder); {:.3} N at {} (H = 0.25 m cylinder)",
            tmin11.min.0,
            p3(&tmin11.min.1),
            tmin25.min.0,
            p3(&tmin25.min.1)
        ),
        rel(tmin11.min.0, printed::T_MIN),
        &format!(
            "physically impossible as printed: the eq. (11) cylinder's bottom \
            rim lies on |p| = p_max where F_k = 0, so every cable pulls \
            upwards and no downward acceleration above g can be made; the H = \
            0.25 m cylinder's rim (|p| = {rim25:.3} m) lies beyond p_max = \
            {pmax} m, outside the spring range altogether"
        ),
    );
    r.row(
        "T_max over the task workspace, k = 1300, L_s = 0.6, 5 \
        g",
        format!("{} N (Fig. 7)", printed::T_MAX),
        format!(
            "{:.3} N at {} (eq. 11); {:.3} N at {} (H = 0.25 m)",
            tmax11.max.0,
            p3(&tmax11.max.1),
            tmax25.max.0,
            p3(&tmax25.max.1)
        ),
        rel(tmax11.max.0, printed::T_MAX),
        "no set of the paper's definitions reproduces 280 N with eq. (14); \
            the paper's value came from a 'boundary search' at a few \
            positions (eq. 23), whose printed positions are themselves \
            inconsistent (rows below)",
    );
    for (k, (name, p)) in eq23.iter().enumerate() {
        let e = ev(p, &req);
        let inside = cyl25.contains(p);
        let why = match k {
            0 => "the top face's centre: where the spring is most compressed, so \
                all three T_i \
                are largest there (wsmap agrees: see the T_i rows below)"
                .to_string(),
            1 => format!(
                "on the bottom face at {:.3} H from the axis; wsmap's least T_1 lies \
                on the bottom rim (row below)",
                (p.x * p.x + p.y * p.y).sqrt() / hh
            ),
            _ => format!(
                "printed as (1,25H, ∓1,25√2H): read as 1.25H and 1.25√2H. That is \
                {:.3} H from the axis, outside the 2H cylinder, and not s_n^1 \
                turned by ±120° (which would be ({:.4}, {:+.4}) m), as the 120° \
                symmetry of the groups requires",
                (p.x * p.x + p.y * p.y).sqrt() / hh,
                crate::physics::rotate_z(&eq23[1].1, if k == 2 { -120.0 } else { 120.0 }).x,
                crate::physics::rotate_z(&eq23[1].1, if k == 2 { -120.0 } else { 120.0 }).y
            ),
        };
        r.row(
            &format!("eq. (23) position {name} (H = 0.25 m)"),
            p3(p),
            format!(
                "T_min {:.3} N, T_max {:.3} N there; {}",
                e.t_min,
                e.t_max,
                if inside {
                    "inside the cylinder".to_string()
                } else {
                    format!(
                        "outside the cylinder (radius {:.4} m > {:.3} m)",
                        (p.x * p.x + p.y * p.y).sqrt(),
                        cyl25.radius
                    )
                }
            ),
            "—".into(),
            &why,
        );
    }
    let azimuth = |v: &Vec3| v.y.atan2(v.x).to_degrees();
    for i in 0..3 {
        r.row(
            &format!(
                "where T_{} is least / largest (H = 0.25 m \
            cylinder)",
                i + 1
            ),
            "s_n^i / s_m of eq. (23)".into(),
            format!(
                "least {:.3} N at {} (azimuth {:.1}°); largest {:.3} N at \
                {}",
                group_min[i].min.0,
                p3(&group_min[i].min.1),
                azimuth(&group_min[i].min.1),
                group_max[i].max.0,
                p3(&group_max[i].max.1)
            ),
            "—".into(),
            "computed at the cylinder grid's points only: T_2 and T_3 mirror \
                each other (y → \
                −y), as the groups' mirror symmetry about the x axis requires; \
                the 120° rotation symmetry holds for the equations \
                (tests/physics.rs) but the square grid does not share it, and T_i \
                varies slowly along the rim, so the grid minima need not sit 120° \
                apart",
        );
    }
}

/// The acceleration capability of Fig. 9 over the task, with only f_min and only f_max.
fn accel_rows(r: &mut Report, m: &Model) {
    let Model {
        mech,
        d,
        pmin,
        pmax,
        cyl11,
        cyl25,
        n,
        ..
    } = *m;
    let ev = |p: &Vec3, r: &Requirements| m.ev(p, r);
    // Acceleration capability with only the f_min = 10 N limit, and only the f_max = 280 N one.
    let (only_fmin, only_fmax) = fig9_limits();
    let acc = |cyl: &Cylinder, r: &Requirements| {
        scan(cyl, n, &|p| {
            let e = ev(p, r);
            if e.reachable {
                e.accel_max
            } else {
                f64::NAN
            }
        })
    };
    let (an25, am25, an11, am11) = (
        acc(&cyl25, &only_fmin),
        acc(&cyl25, &only_fmax),
        acc(&cyl11, &only_fmin),
        acc(&cyl11, &only_fmax),
    );
    // A task cylinder that stays clear of p_max: the paper's h = 0.95 m bottom face with the
    // radius shrunk until the rim is 5 cm inside p_max.
    let safe = Cylinder {
        radius: ((pmax - 0.05).powi(2) - printed::H_INITIAL.powi(2))
            .max(0.0)
            .sqrt()
            .min(0.5),
        top: pmin,
        bottom: printed::H_INITIAL.min(pmax - 0.05),
    };
    let (an_safe, am_safe) = (acc(&safe, &only_fmin), acc(&safe, &only_fmax));
    // A variant reading of Fig. 9: the largest a_i^n over groups (instead of the least).
    let an25_any = scan(&cyl25, n, &|p| {
        let e = ev(p, &only_fmin);
        if !e.reachable {
            return f64::NAN;
        }
        let t = crate::physics::pose_terms(
            &mech,
            &crate::physics::winch_points(&mech),
            &Directions::Exact,
            p,
        );
        let fk = crate::physics::spring_force(&mech, &d, t.leg);
        (0..3)
            .map(|i| {
                crate::physics::capability_term(
                    crate::physics::rest_tension(fk, t.share[i], t.weight[i]) - only_fmin.fmin,
                    t.inv_lo[i],
                )
            })
            .fold(f64::NEG_INFINITY, f64::max)
    });

    r.row(
        "largest acceleration over the task, f_min = 10 N (Fig. \
        9)",
        format!("{} m/s²", printed::A_MAX_FMIN),
        format!(
            "{:.1} m/s² (H = 0.25 m), {:.1} (eq. 11), {:.1} (clear of p_max)",
            an25.max.0, an11.max.0, an_safe.max.0
        ),
        rel(an25.max.0, printed::A_MAX_FMIN),
        &format!(
            "eq. (24)–(27) evaluated exactly over reachable task points; \
            taking the largest a_i^n over the groups instead of the least \
            gives {:.1} m/s², still far from the printed value: no reading of \
            the task or of eq. (27) tried reproduces it (the paper states \
            neither its grid nor its task for Fig. 9)",
            an25_any.max.0
        ),
    );
    r.row(
        "least acceleration over the task, f_min = 10 N (Fig. \
        9)",
        format!("{} m/s²", printed::A_MIN_FMIN),
        format!(
            "{:.1} m/s² at {} (H = 0.25 m), {:.1} (eq. 11), {:.1} (clear of p_max)",
            an25.min.0,
            p3(&an25.min.1),
            an11.min.0,
            an_safe.min.0
        ),
        rel(an25.min.0, printed::A_MIN_FMIN),
        "near p_max the spring force vanishes and the capability falls \
            below g (negative where rest already violates f_min), so a \
            positive least value of 50.4 m/s² ≈ 5.1 g cannot hold over a task \
            that reaches p_max",
    );
    r.row(
        "largest acceleration over the task, f_max = 280 N (Fig. 9)",
        format!("{} m/s²", printed::A_MAX_FMAX),
        format!(
            "{:.1} m/s² (H = 0.25 m), {:.1} (eq. 11), {:.1} (clear of p_max)",
            am25.max.0, am11.max.0, am_safe.max.0
        ),
        rel(am25.max.0, printed::A_MAX_FMAX),
        "a_i^m of eq. (25) exactly; see the row above for why the task matters",
    );
    r.row(
        "least acceleration over the task, f_max = 280 N (Fig. 9)",
        format!("{} m/s²", printed::A_MIN_FMAX),
        format!(
            "{:.1} m/s² at {} (H = 0.25 m), {:.1} (eq. 11), {:.1} (clear of p_max)",
            am25.min.0,
            p3(&am25.min.1),
            am11.min.0,
            am_safe.min.0
        ),
        rel(am25.min.0, printed::A_MIN_FMAX),
        "a_i^m is least where the spring is most compressed (top face)",
    );
}

/// A sweep's answer in words: the grid optimum (or why there is none) and the exact one.
fn opt(s: &SweepSummary) -> String {
    let grid = match (&s.optimum, &s.no_feasible_design) {
        (Some(o), _) => {
            let c = &o.candidate;
            format!(
                "k = {} N/m, L_s = {} m (T_min {:.2} N, T_max {:.2} N, H {:.3} \
                m)",
                jnum(c.k),
                jnum(c.ls),
                c.t_min.unwrap_or(f64::NAN),
                c.t_max.unwrap_or(f64::NAN),
                c.task_height
            )
        }
        (None, Some(d)) => format!(
            "none feasible: {} of {} candidates have T_min < f_min, {} \
            leave task points unreachable",
            d.t_min_below_fmin.unwrap_or(0),
            s.candidates,
            d.task_not_reachable
        ),
        (None, None) => "none feasible".into(),
    };
    // Beside the grid optimum, the rule's optimum with k continuous (the exact design curve).
    let exact = match &s.optimum_exact {
        Some(e) => format!(
            "; exact (k continuous): k = {:.1} N/m at L_s = {} m (T_max {:.2} N{})",
            e.k,
            jnum(e.ls),
            e.t_max.unwrap_or(f64::NAN),
            if e.inside_requested_k_range {
                ""
            } else {
                ", outside the swept k range"
            }
        ),
        None => "; exact (k continuous): no k works for any L_s".into(),
    };
    grid + &exact
}

/// Stage 3: The rows read from the runs: the design the sweeps find, the trajectory's jumps and
/// tensions, the door path's lengths, the workspace volumes.
pub(super) fn run_rows(r: &mut Report, parts: &Parts, n: usize) {
    let (sw, tp, td, map) = (
        &parts.sweeps,
        &parts.traj_paper,
        &parts.traj_door,
        &parts.map,
    );

    r.row(
        "design (rule: T_min ≥ 10 N, H ≥ 0.25 m, least \
        T_max)",
        format!("k = {} N/m, L_s = {} m", printed::K, printed::LS),
        format!("eq. (11) task: {}", opt(&sw[0])),
        "—".into(),
        "with the task of eq. (11) no spring can meet T_min ≥ f_min at 5 \
            g: the task always touches p_max (docs/MODEL.md §7), where the \
            spring share α = (L_s + S − |p|) ρ_i/3|p| vanishes: on the bottom \
            rim, a task point on every grid, no k changes the tensions, so \
            the design curve has no k for any L_s (optimum_exact is null; \
            design_curve.csv gives the reason per L_s)",
    );
    r.row(
        "design, H = 0.25 m task (the paper's final \
        task)",
        format!("k = {} N/m, L_s = {} m", printed::K, printed::LS),
        opt(&sw[1]),
        "—".into(),
        "the same placement with the paper's fixed H: its rim reaches or \
            passes p_max for small L_s; the sweep reports what remains",
    );
    r.row(
        "design, envelope of the eq. (44) \
        trajectory",
        "—".into(),
        opt(&sw[2]),
        "—".into(),
        "positions of eq. (44) as the task; the least T_max design that \
            keeps T_min ≥ 10 N at 5 g in every direction along the path",
    );
    let circle = match tp.jumps.iter().find(|x| x.velocity_jump.is_some()) {
        Some(vj) => format!(
            "velocity jump of {:.4} m/s at t = {} s (impulse {:.3} N·s)",
            vj.velocity_jump_norm.unwrap_or(f64::NAN),
            jnum(vj.t),
            vj.impulse.unwrap_or(f64::NAN)
        ),
        None => "no velocity jump".into(),
    };
    r.row(
        "eq. (44): circle \
        start",
        "from rest at t = 0.6 s (implied)".into(),
        circle,
        "—".into(),
        "x = 0.2 cos(5π(t−0.6)/2), y = 0.2 sin(…) starts at 0.2 · 5π/2 \
            m/s; finite cable tensions cannot make it",
    );
    let peak_a = tp
        .jumps
        .iter()
        .map(|x| x.accel_jump_norm)
        .fold(0.0f64, f64::max);
    r.row(
        "eq. (44): accelerations",
        "design requirement 5 g = 49.05 m/s²".into(),
        format!(
            "up to {peak_a:.2} m/s² ({:.1} g) in the x move",
            peak_a / 9.81
        ),
        rel(peak_a, 49.05),
        "0.1 (10π)² = 98.7 m/s²: the paper's test trajectory asks twice \
            its design acceleration",
    );
    r.row(
        "eq. (44): cable driving forces (Fig. 10)",
        "positive, 'consistent with ADAMS'".into(),
        {
            let (least, peak) = (
                tp.least_tension.unwrap_or(AtTime {
                    value: f64::NAN,
                    t: f64::NAN,
                }),
                tp.peak_tension.unwrap_or(AtTime {
                    value: f64::NAN,
                    t: f64::NAN,
                }),
            );
            let first = tp
                .limits
                .first_violation
                .as_ref()
                .map_or("null".into(), |f| jnum(f.t));
            format!(
                "least {:.2} N at t = {:.3} s, largest {:.2} N at t = {:.3} s; \
                    first violation \
            of f_min at t = {first} s",
                least.value, least.t, peak.value, peak.t
            )
        },
        "—".into(),
        "inverse dynamics of eq. (42) with m_r = 0; forward dynamics \
            reproduces the \
        path to < 1e-6 m on each smooth stretch",
    );
    if let Some(rows) = &td.waypoint_lengths {
        let l: Vec<String> = rows
            .iter()
            .map(|w| {
                format!(
                    "{} ({:.4}, {:.4}, {:.4})",
                    w.point, w.rho[0], w.rho[1], w.rho[2]
                )
            })
            .collect();
        r.row(
            "group lengths ρ_1..3 at N0…N6 (Fig. \
            13)",
            "plotted only, no numbers".into(),
            l.join("; ") + " m",
            "—".into(),
            "inverse kinematics eq. (5); Table 2 says six points N_h (h = 1…6) \
                but lists seven, N0…N6",
        );
    }
    let vols = &map.results.volumes_m3;
    r.row(
        "reachable workspace (Fig. \
        4–5)",
        "shape only".into(),
        format!(
            "{:.4} m³ reachable, {:.4} m³ statically feasible, {:.4} m³ \
            feasible at 5 g (grid {n}³)",
            vols.reachable,
            vols.static_feasible.unwrap_or(f64::NAN),
            vols.feasible
        ),
        "—".into(),
        "spring range, ±45° swing and T_i > 0 at rest (docs/MODEL.md §3)",
    );
}

/// Stage 4: The misprints the table does not list, what the requirements admit, the figures.
pub(super) fn closing_sections(r: &mut Report, parts: &Parts) {
    let map = &parts.map;

    let _ = writeln!(r.text, "\n## Other misprints and inconsistencies found\n");
    for line in [
        "eq. (18) divides by 6p and halves U⁻¹(maε − mg) — the tension of \
            one cable t = T_i/2 — \
            while eq. (19) and everything after use the group tension T_i \
            with 3p; eq. (19) also has the wrong sign in front of its last \
            term (docs/MODEL.md §4).",
        "eq. (20), second line: the largest tension has `mg` where `ma` \
            belongs (docs/MODEL.md \
            §4).",
        "eq. (29) gives the kinetic energy (m + m_r/l²) v²/2 but eq. (31) \
            and (42) use m + \
            m_r/l; neither is dimensionally a mass unless m_r is a moment of \
            inertia about O (kg·m²), while eq. (30) uses m_r as a mass. No \
            value of m_r is given; wsmap defaults to m_r = 0.",
        "eq. (34): the virtual work of the cables is written T_1δx + T_2δx \
            + T_3δx; it is Σ T_i \
            u_i · δq, which is what eq. (36)–(40) then use (U_j T).",
        "eq. (40) divides by δy and writes U_2 T; it is δz and U_3 T.",
        "eq. (41): the lower bound N_l = −l cos(π/4)[1 1 1]ᵀ allows z down \
            to −0.71 l, i.e. \
            above the base; the swing and spring limits give p_min cos 45° ≤ \
            z ≤ p_max.",
        "eq. (23) places s_n^2 and s_n^3 outside the task cylinder and \
            breaks the groups' 120° \
            symmetry (table above).",
        "The chosen design's T_min = 10 N at 5 g contradicts eq. (14) at \
            any task point with \
            |p| = p_max, which the task of eq. (11) always contains \
            (docs/MODEL.md §7).",
    ] {
        let _ = writeln!(r.text, "- {line}");
    }
    let _ = writeln!(r.text, "\n## What the paper's requirements admit\n");
    for ((name, task, _), s) in SWEEPS.iter().zip(&parts.sweeps) {
        let _ = writeln!(r.text, "- `--task {task}` ({name}): {}.", opt(s));
    }
    let _ = writeln!(
        r.text,
        "\nEach sweep folder holds `sweep.csv`, `summary.json` and the \
        contour maps; the \"why\" of an infeasible task is in \
            `map/summary.json`.\n"
    );
    let _ = writeln!(r.text, "## Figures\n");
    for (fig, what, file) in [
        (
            "Fig. 4–5",
            "reachable and task workspace, feasibility at 5 g",
            "map/xz_y0_category.png",
        ),
        ("Fig. 4–5", "T_min on the x–z plane", "map/xz_y0_t_min.png"),
        (
            "Fig. 6",
            "T_min at the task cylinder's bottom face",
            &format!(
                "map/{}_t_min.png",
                map.slices
                    .iter()
                    .find(|s| s.what.contains("bottom"))
                    .map_or("xy", |s| s.name.as_str())
            ),
        ),
        (
            "Fig. 7",
            "T_min over (k, L_s), eq. (11) task",
            "sweep_inscribed/t_min.png",
        ),
        (
            "Fig. 7",
            "T_max over (k, L_s), H = 0.25 m task",
            "sweep_h025/t_max.png",
        ),
        (
            "Fig. 7",
            "T_min over (k, L_s), eq. (44) envelope",
            "sweep_path/t_min.png",
        ),
        (
            "Fig. 9",
            "acceleration capability with f_min = 10 N",
            "fig9_fmin10.png",
        ),
        (
            "Fig. 9",
            "acceleration capability with f_max = 280 N",
            "fig9_fmax280.png",
        ),
        (
            "Fig. 10",
            "group tensions along eq. (44)",
            "traj_paper/tensions.png",
        ),
        (
            "Fig. 13",
            "group lengths at the door path's points",
            "traj_door/waypoint_lengths.png",
        ),
    ] {
        let _ = writeln!(
            r.text,
            "- {fig}: {what}: [{file}]({file})\n\n  ![{what}]({file})\n"
        );
    }
}
