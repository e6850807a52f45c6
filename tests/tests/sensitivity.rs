//! The sensitivity study of the claims that rest on the lost Tables 1–2 (issue 16), on a small
//! sample: the sampler only keeps physically valid sets (checked here independently of
//! `sensitivity::check`), the nominal set reproduces the reports' verdicts, the reported counts
//! are a recount of the samples, and REPRODUCTION.md cites what `CITED` says.

use iqv_tests::claims_herman::claims as herman_claims;
use iqv_tests::claims_op::claims as op_claims;
use iqv_tests::rng::Rng;
use iqv_tests::sensitivity::{
    check, climb, draw, index, metric, study, tensor, Arm, ArmParams, Study, Values, NAMES,
};
use iqv_tests::sensitivity_report::{section, spearman, summarize, CITED, HEADING};
use iqv_tests::verdict::Verdict;
use iqv_tests::{herman, herman_op, workspace_root};
use nalgebra::Matrix3;
use std::sync::OnceLock;

/// Kept sets per arm in this test.
const SMALL: usize = 3;

fn studies() -> &'static [Study] {
    static S: OnceLock<Vec<Study>> = OnceLock::new();
    S.get_or_init(|| {
        Arm::ALL
            .iter()
            .map(|&a| study(a, SMALL, 1000 + a as u64).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    })
}

/// Positive definite by Cholesky (no eigen-decomposition, unlike `check`).
fn positive_definite(a: &Matrix3<f64>) -> bool {
    a.cholesky().is_some()
}

/// Physically realizable COM inertia: J ≻ 0 and Σ = ½ tr(J)·I − J ⪰ 0 (Σ is the mass
/// distribution's second moment; Σ ⪰ 0 is the triangle inequality on the principal moments).
fn realizable(j: &Matrix3<f64>) -> bool {
    let sigma = Matrix3::identity() * (0.5 * j.trace()) - j;
    // Sylvester on Σ + εI: PSD up to rounding.
    let s = sigma + Matrix3::identity() * 1e-12 * j.trace();
    positive_definite(j) && positive_definite(&s)
}

fn independently_valid(v: &Values) -> Result<(), String> {
    for k in 0..3 {
        let (l, m) = (v[k], v[3 + k]);
        if l <= 0.0 || m <= 0.0 {
            return Err(format!("link {}: l {l}, m {m}", k + 1));
        }
        let j = tensor(v, k);
        if !realizable(&j) {
            return Err(format!("link {}: inertia {j} not realizable", k + 1));
        }
        if k > 0 {
            // Every principal moment ≤ m l²/4 ⇔ m l²/4·I − J ⪰ 0.
            let room = Matrix3::identity() * (m * l * l / 4.0 * (1.0 + 1e-12)) - j;
            if !positive_definite(&(room + Matrix3::identity() * 1e-15)) {
                return Err(format!("link {}: inertia above m l²/4", k + 1));
            }
            let cx = v[24 + 3 * k];
            if !(0.0..=l).contains(&cx) {
                return Err(format!("link {}: COM {cx} off the link", k + 1));
            }
        }
    }
    Ok(())
}

#[test]
fn parameter_sets_round_trip_through_every_model() {
    use iqv_models::yasukawa_heavy::YasukawaHeavyParams;
    use iqv_models::{ddarm::DdarmParams, yasukawa::YasukawaParams};
    let d = DdarmParams::DEFAULT;
    assert_eq!(d.with_values(&d.values()), d);
    assert_eq!(d.values()[index("m2").unwrap()], d.m2);
    assert_eq!(d.values()[index("cz3").unwrap()], d.cz3);
    let y = YasukawaParams::DEFAULT;
    assert_eq!(y.values()[index("jxy1").unwrap()], y.jxy1);
    let h = YasukawaHeavyParams::DEFAULT;
    let mut v = h.values();
    v[index("jyy3").unwrap()] = 2.5;
    let h2 = h.with_values(&v);
    assert_eq!(h2.jyy3, 2.5);
    assert_eq!(
        h2.fv1, h.fv1,
        "friction is not a shared parameter and is kept"
    );
    assert_eq!(NAMES.len(), v.len());
}

#[test]
fn the_sampler_keeps_only_physically_valid_sets_and_the_published_values() {
    for arm in Arm::ALL {
        let (nominal, fixed) = (arm.nominal(), arm.fixed());
        let mut rng = Rng::new(7);
        let (mut kept, mut refused) = (0, 0);
        for _ in 0..20_000 {
            let v = draw(&mut rng, &nominal, &fixed);
            for i in (0..NAMES.len()).filter(|&i| fixed[i]) {
                assert_eq!(v[i], nominal[i], "{}: fixed {} moved", arm.name(), NAMES[i]);
            }
            match check(&v) {
                Ok(()) => {
                    kept += 1;
                    if let Err(e) = independently_valid(&v) {
                        panic!("{}: kept an invalid set: {e}", arm.name());
                    }
                }
                Err(_) => refused += 1,
            }
        }
        // Both branches are exercised: the ranges are wide enough to produce invalid tensors.
        assert!(
            kept > 20 && refused > 1000,
            "{}: kept {kept}, refused {refused}",
            arm.name()
        );
    }
    for st in studies() {
        for x in &st.samples {
            independently_valid(&x.values).unwrap_or_else(|e| panic!("{}: {e}", st.arm.name()));
        }
    }
}

#[test]
fn check_refuses_the_chapters_invalid_gvc_list_and_other_bad_sets() {
    // Herman's GVC operational-space list sets J_zz2 = 2.0 with J_xx2 = 0.6, J_yy2 = 0.8.
    let mut v = Arm::Heavy.nominal();
    v[index("jzz2").unwrap()] = 2.0;
    assert!(check(&v).unwrap_err().contains("triangle"));
    assert!(independently_valid(&v).is_err());
    let mut v = Arm::Ddarm.nominal();
    v[index("jxy2").unwrap()] = 0.5; // |J_xy| > √(J_xx J_yy): indefinite
    assert!(check(&v).unwrap_err().contains("positive definite"));
    let mut v = Arm::Ddarm.nominal();
    v[index("m3").unwrap()] = 1.0; // a forearm too light for its inertia
    assert!(check(&v).unwrap_err().contains("m l²/4"));
    let mut v = Arm::Yasukawa.nominal();
    v[index("cx2").unwrap()] = 1.0; // beyond l2 = 0.8
    assert!(check(&v).unwrap_err().contains("off the link"));
    for arm in Arm::ALL {
        assert_eq!(check(&arm.nominal()), Ok(()), "{}", arm.name());
    }
}

#[test]
fn the_nominal_set_reproduces_the_reports_verdicts() {
    let (yas, dd, dd_gvc) = (
        herman::yasukawa().unwrap(),
        herman::ddarm().unwrap(),
        herman::ddarm_gvc().unwrap(),
    );
    let (gvc, ngvc) = (
        herman_op::gvc_case().unwrap(),
        herman_op::ngvc_case().unwrap(),
    );
    let mut reported = herman_claims(&yas, &dd, &dd_gvc);
    reported.extend(op_claims(&gvc, &ngvc));
    for st in studies() {
        for (c, id) in st.arm.claims().iter().enumerate() {
            let want = reported
                .iter()
                .find(|x| x.id == *id)
                .map(|x| x.verdict)
                .unwrap_or_else(|| panic!("{id} not reported"));
            assert_eq!(st.nominal.outcome.verdicts[c], want, "{id}");
        }
    }
}

#[test]
fn the_reported_counts_are_a_recount_of_the_samples() {
    let summaries: Vec<_> = studies().iter().flat_map(|s| summarize(s, None)).collect();
    assert_eq!(summaries.len(), 5);
    let text = section(studies(), &summaries);
    for (st, sm) in studies()
        .iter()
        .flat_map(|st| summarize(st, None).into_iter().map(move |sm| (st, sm)))
    {
        let c = st.arm.claims().iter().position(|id| *id == sm.id).unwrap();
        // Rerun every sample: the study is deterministic and its count is the recount.
        let (mut holds, mut partly) = (0, 0);
        for x in &st.samples {
            let v = st.arm.evaluate(&x.values).unwrap().verdicts[c];
            assert_eq!(v, x.outcome.verdicts[c], "{} not deterministic", sm.id);
            holds += usize::from(v == Verdict::Holds);
            partly += usize::from(v == Verdict::HoldsPartly);
        }
        assert_eq!(
            (sm.holds, sm.partly, sm.of),
            (holds, partly, SMALL),
            "{}",
            sm.id
        );
        let cell = |n: usize| format!("{n} ({:.0} %)", 100.0 * n as f64 / SMALL as f64);
        let row = format!(
            "| {} | {} | {} | {} | {} |",
            sm.id,
            st.arm.name(),
            sm.nominal.label(),
            cell(holds),
            cell(partly)
        );
        assert!(text.contains(&row), "section lacks {row}");
    }
}

#[test]
fn the_search_stays_plausible_and_never_moves_against_the_claim() {
    let st = &studies()[1]; // the light Yasukawa arm: one run per set, the cheapest
    assert_eq!(st.arm, Arm::Yasukawa);
    let dir = metric("C6").2;
    let order = [index("cx3").unwrap(), index("l3").unwrap()];
    let end = climb(st.arm, 0, &st.nominal, &order, 1);
    check(&end.values).unwrap();
    assert!(dir * (end.outcome.metrics[0] - st.nominal.outcome.metrics[0]) >= 0.0);
    let moved: Vec<&str> = (0..NAMES.len())
        .filter(|&i| end.values[i] != st.nominal.values[i])
        .map(|i| NAMES[i])
        .collect();
    assert!(moved.iter().all(|n| ["cx3", "l3"].contains(n)), "{moved:?}");
}

#[test]
fn spearman_ranks_ties_and_constants() {
    let x = [1.0, 2.0, 3.0, 4.0];
    assert!((spearman(&x, &[10.0, 20.0, 25.0, 100.0]) - 1.0).abs() < 1e-12);
    assert!((spearman(&x, &[4.0, 3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    // Ties get their mean rank: ranks (0.5, 0.5, 2, 3) against (0, 1, 2, 3).
    let r = spearman(&[1.0, 1.0, 2.0, 3.0], &x);
    assert!((r - 0.948_683_298_050_513_8).abs() < 1e-12, "{r}");
    assert!(spearman(&x, &[5.0; 4]).is_nan());
}

/// REPRODUCTION.md's section carries the counts the claims cite (`CITED`, which `reproduce`
/// checks against the full study).
#[test]
fn reproduction_md_section_agrees_with_the_cited_numbers() {
    let file = std::fs::read_to_string(workspace_root().join("REPRODUCTION.md")).unwrap();
    let (_, sec) = file
        .split_once(HEADING)
        .expect("REPRODUCTION.md has no sensitivity section: run reproduce");
    for c in CITED {
        let cell = |n: usize| format!("{n} ({:.0} %)", 100.0 * n as f64 / c.of.max(1) as f64);
        let row = sec
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", c.id)))
            .unwrap_or_else(|| panic!("no row for {}", c.id));
        assert!(
            row.contains(&format!("| {} | {} |", cell(c.holds), cell(c.partly))),
            "{}: {row}",
            c.id
        );
        if let Some(v) = c.searched {
            assert!(row.contains(&format!("({})", v.label())), "{}: {row}", c.id);
        }
    }
}
