//! The conductance models of `[thermal] conductance`: the keyword picks the
//! model (two bodies through a contact and a bond, H against the formula
//! written out here, and the two-body step that H gives), the dimension's
//! default is today's law, an unknown keyword is refused with the known
//! ones, and a model of the other dimension is refused with the reason.

mod common;
use common::*;
use grit_thermal::description::ThermalDescription;
use grit_thermal::unit::Block;
use grit_thermal::{ConductanceKind, SetupError, ThermalMaterial, ThermalSetup, ThermalUnit};
use std::f64::consts::PI;

const K: [f64; 2] = [2.0, 40.0];
const C: [f64; 2] = [1.5, 0.5];
const R: [f64; 2] = [1e-3, 2e-3];
const T0: [f64; 2] = [300.0, 400.0];

/// Two particles of conductivities `K`, capacities `C` and radii `R`, in
/// `dimension`, with the model `conductance`.
fn two_bodies(dimension: usize, conductance: Option<ConductanceKind>) -> ThermalUnit {
    let mut setup = ThermalSetup::new(C.to_vec(), T0.to_vec());
    setup.dimension = dimension;
    setup.materials = vec![ThermalMaterial::new(K[0]), ThermalMaterial::new(K[1])];
    setup.material = vec![0, 1];
    setup.conductance = conductance;
    let mut u = initialised(ThermalUnit::new(setup, 1, vec![], "m", "J").unwrap());
    set_block(&mut u, Block::Radius, &R);
    u
}

/// H of one pair (radius, length) after one step of `h`.
fn conductance_of(u: &mut ThermalUnit, radius: f64, length: f64, h: f64) -> f64 {
    set_pairs(u, &[(1, 2, radius, length)]);
    step(u, h);
    u.graph().conductances()[0]
}

fn harmonic_mean() -> f64 {
    2.0 * K[0] * K[1] / (K[0] + K[1])
}

/// The expected H of each model, written out from its formula.
fn expected(kind: ConductanceKind, a: f64, bond_length: f64) -> (f64, f64) {
    let k = harmonic_mean();
    match kind {
        // 2 k̄ a; k̄ π r² / L.
        ConductanceKind::BatchelorOBrien => (2.0 * k * a, k * PI * a * a / bond_length),
        // 1/H = Σ (ln(R/a) + 3/2)/(π k); k̄ 2 r / L.
        ConductanceKind::DiscConstriction => {
            let rc = |k: f64, r: f64| ((r / a).ln() + 1.5) / (PI * k);
            (
                1.0 / (rc(K[0], R[0]) + rc(K[1], R[1])),
                k * 2.0 * a / bond_length,
            )
        }
    }
}

#[test]
fn the_keyword_picks_the_model_and_its_h() {
    let (a, bond_length, h) = (5e-5, 3e-3, 1e-3);
    for &kind in ConductanceKind::ALL {
        let dimension = kind.info().dimensions[0];
        let (contact, bond) = expected(kind, a, bond_length);
        let mut u = two_bodies(dimension, Some(kind));
        let got = conductance_of(&mut u, a, 0.0, h);
        assert!(
            (got / contact - 1.0).abs() < 1e-14,
            "{kind} contact: H = {got:e}, formula {contact:e}"
        );
        // The step used it: backward Euler on two bodies,
        // ΔT₁ = ΔT₀ / (1 + H (1/C₁ + 1/C₂) h).
        let t = temperatures(&u);
        let decay = (T0[1] - T0[0]) / (1.0 + got * (1.0 / C[0] + 1.0 / C[1]) * h);
        assert!(
            ((t[1] - t[0]) / decay - 1.0).abs() < 1e-12,
            "{kind}: ΔT = {}, two-body backward Euler {decay}",
            t[1] - t[0]
        );
        let got = conductance_of(&mut u, a, bond_length, h);
        assert!(
            (got / bond - 1.0).abs() < 1e-14,
            "{kind} bond: H = {got:e}, formula {bond:e}"
        );
    }
}

#[test]
fn without_a_keyword_each_dimension_keeps_todays_law() {
    let (a, h) = (5e-5, 1e-3);
    for (dimension, kind) in [
        (3, ConductanceKind::BatchelorOBrien),
        (2, ConductanceKind::DiscConstriction),
    ] {
        let mut default = two_bodies(dimension, None);
        let mut named = two_bodies(dimension, Some(kind));
        for length in [0.0, 3e-3] {
            let d = conductance_of(&mut default, a, length, h);
            let n = conductance_of(&mut named, a, length, h);
            assert_eq!(d.to_bits(), n.to_bits(), "{dimension}D, length {length}");
        }
        assert_eq!(temperatures(&default), temperatures(&named));
    }
}

fn refused(dimension: usize, kind: ConductanceKind) -> (String, String) {
    let mut setup = ThermalSetup::new(C.to_vec(), T0.to_vec());
    setup.dimension = dimension;
    setup.conductance = Some(kind);
    match ThermalUnit::new(setup, 1, vec![], "m", "J") {
        Err(e @ SetupError::Invalid { .. }) => (e.key().to_string(), e.to_string()),
        Ok(_) => panic!("{kind} accepted in {dimension}D"),
    }
}

#[test]
fn a_model_of_the_other_dimension_is_refused_with_the_reason() {
    let (key, message) = refused(2, ConductanceKind::BatchelorOBrien);
    assert_eq!(key, "conductance");
    assert!(
        message.starts_with(
            "conductance: \"batchelor_obrien\" holds in 3D only, and the scene is 2D: "
        ),
        "{message}"
    );
    assert!(
        message.contains("a conductance per unit thickness (W/(m·K))"),
        "{message}"
    );
    let (key, message) = refused(3, ConductanceKind::DiscConstriction);
    assert_eq!(key, "conductance");
    assert!(
        message.starts_with(
            "conductance: \"disc_constriction\" holds in 2D only, and the scene is 3D: "
        ),
        "{message}"
    );
    assert!(message.contains("spheres in 3D need"), "{message}");
}

#[test]
fn an_unknown_keyword_is_refused_with_the_known_ones() {
    let e = ConductanceKind::from_keyword("lens")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "unknown conductance model \"lens\"; the known ones are \"batchelor_obrien\", \"disc_constriction\""
    );
    // The same refusal from an FMU's resources (thermal.json).
    let mut setup = ThermalSetup::new(C.to_vec(), T0.to_vec());
    setup.conductance = Some(ConductanceKind::BatchelorOBrien);
    let description = ThermalDescription {
        guid: "g".into(),
        setup,
        pair_capacity: 1,
        monitored: vec![],
        length: "m".into(),
        energy: "J".into(),
        threads: 1,
    };
    let json = serde_json::to_string(&description).unwrap();
    assert!(
        json.contains("\"conductance\":\"batchelor_obrien\""),
        "{json}"
    );
    let back: ThermalDescription = serde_json::from_str(&json).unwrap();
    assert_eq!(back, description);
    let bad = json.replace("batchelor_obrien", "lens");
    let e = serde_json::from_str::<ThermalDescription>(&bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown conductance model \"lens\"; the known ones are"),
        "{e}"
    );
    // A description without the key (an older thermal.json) takes the default.
    let old = json.replace(",\"conductance\":\"batchelor_obrien\"", "");
    assert!(!old.contains("conductance"), "{old}");
    let back: ThermalDescription = serde_json::from_str(&old).unwrap();
    assert_eq!(back.setup.conductance, None);
    assert_eq!(
        back.setup.conductance_model(),
        ConductanceKind::BatchelorOBrien
    );
}
