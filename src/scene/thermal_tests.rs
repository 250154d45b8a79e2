//! Tests of the `[thermal]` and `[coupling]` sections.

use grit_coupling::Scheme;
use grit_thermal::{IntegratorKind, LinearSolverKind, Preconditioner};

use super::tests::{line_of, refused};
use super::*;

/// A valid coupled scene: two materials, a fixed wall held at a temperature.
const COUPLED: &str = r#"title = "coupled"

[domain]
dimension = 3

[time]
step_fraction = 0.1

[stop]
end_time = 1.0

[output]
every = 20

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5

[[material]]
name = "oxide"
density = 3000.0
stiffness = 1.0e5

[[group]]
name = "wall"
motion = "fixed"

[[solid]]
name = "piece"
stiffness = 1.0e6
tangential_stiffness = 5.0e5
yield_force = 10.0

[[particles]]
material = "steel"
group = "wall"
solid = "piece"
positions = [[0.0, 0.0, 0.0], [0.002, 0.0, 0.0]]
radius = 0.001

[[particles]]
material = "oxide"
positions = [[0.0, 0.0, 0.005]]
radius = 0.001

[thermal]
initial_temperature = 300.0
integrator = "crank_nicolson"
solver = "iterative"
tolerance = 1e-8
preconditioner = "chebyshev4"
monitor = ["piece", "wall"]
profile_axis = "z"
profile_bins = 8

[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = 470.0
expansion = 1.2e-5

[[thermal.material]]
material = "oxide"
conductivity = 2.0
specific_heat = 800.0
conductivity_slope = -1e-3

[[thermal.imposed]]
group = "wall"
temperature = 350.0

[[thermal.solid]]
solid = "piece"
softening_temperature = 900.0

[coupling]
scheme = "parallel"
ratio = 5
pair_capacity = 64
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(COUPLED.contains(from), "`{from}` not in COUPLED");
    COUPLED.replacen(from, to, 1)
}

/// 1-based line of the `n`-th (from 0) line containing `needle`.
fn nth_line_of(src: &str, needle: &str, n: usize) -> usize {
    src.lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .nth(n)
        .map(|(i, _)| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not {n} times in the source"))
}

#[test]
fn a_coupled_scene_is_read_with_every_key() {
    let s = parse(COUPLED, "c.toml").unwrap();
    let t = s.thermal.as_ref().unwrap();
    assert_eq!(t.initial_temperature, 300.0);
    assert_eq!(t.integrator, IntegratorKind::CrankNicolson);
    assert_eq!(t.solver.kind, LinearSolverKind::Iterative);
    assert_eq!(t.solver.tolerance, 1e-8);
    assert_eq!(
        t.solver.preconditioner,
        Preconditioner::Chebyshev { degree: 4 }
    );
    assert_eq!(t.materials[0].conductivity, 50.0);
    assert_eq!(t.materials[1].specific_heat, Some(800.0));
    let d = t.materials[1].temperature_dependence.as_ref().unwrap();
    assert_eq!(
        (d.reference_temperature, d.conductivity_slope),
        (300.0, -1e-3)
    );
    assert_eq!(t.expansion, [1.2e-5, 0.0]);
    assert_eq!(
        t.softening,
        [Some(grit_mechanical::softening::SofteningLaw::Linear {
            temperature: 900.0
        })]
    );
    assert!(t.two_way());
    assert_eq!(t.imposed[0].group, 1);
    assert_eq!(t.imposed[0].value, 350.0);
    assert_eq!(t.monitor[0].selection, ParticleSelection::Solid(0));
    assert_eq!(t.monitor[1].selection, ParticleSelection::Group(1));
    assert_eq!(t.profile, Some((2, 8)));
    let c = s.coupling.as_ref().unwrap();
    assert_eq!(c.scheme, Scheme::Parallel);
    assert_eq!(c.step, CommunicationStep::Ratio(5));
    assert_eq!(c.pair_capacity, Some(64));
}

#[test]
fn defaults_and_a_mechanics_only_scene() {
    let start = COUPLED.find("[coupling]").unwrap();
    let s = parse(&COUPLED[..start], "c.toml").unwrap();
    let c = s.coupling.unwrap();
    assert_eq!(c.scheme, Scheme::Sequential);
    assert_eq!(c.step, CommunicationStep::Ratio(10));
    let start = COUPLED.find("[thermal]").unwrap();
    let s = parse(&COUPLED[..start], "c.toml").unwrap();
    assert!(s.thermal.is_none() && s.coupling.is_none());
    let minimal = edit(
        "integrator = \"crank_nicolson\"\nsolver = \"iterative\"\ntolerance = 1e-8\npreconditioner = \"chebyshev4\"\n",
        "",
    );
    let t = parse(&minimal, "c.toml").unwrap().thermal.unwrap();
    assert_eq!(t.integrator, IntegratorKind::BackwardEuler);
    assert_eq!(t.solver.kind, LinearSolverKind::Auto);
    assert_eq!(t.solver.preconditioner, Preconditioner::default());
}

#[test]
fn the_multigrid_preconditioner_is_read() {
    let src = edit("\"chebyshev4\"", "\"multigrid\"");
    let t = parse(&src, "c.toml").unwrap().thermal.unwrap();
    assert_eq!(t.solver.preconditioner, Preconditioner::Multigrid);
    let src = edit("\"chebyshev4\"", "\"amg\"");
    refused(
        &src,
        line_of(&src, "\"amg\""),
        "preconditioner",
        "must be \"jacobi\", \"multigrid\", \"chebyshev\" or \"chebyshevM\"",
    );
}

#[test]
fn refuses_bad_thermal_keys_with_their_line() {
    let src = edit("conductivity = 50.0", "conductivity = -50.0");
    refused(
        &src,
        line_of(&src, "conductivity = -50"),
        "conductivity",
        "must be finite and > 0, got -50",
    );
    let src = edit("specific_heat = 470.0\n", "");
    refused(
        &src,
        line_of(&src, "[[thermal.material]]"),
        "specific_heat",
        "required key is missing",
    );
    let src = edit("integrator = \"crank_nicolson\"", "integrator = \"rk4\"");
    refused(
        &src,
        line_of(&src, "rk4"),
        "integrator",
        "must be one of \"explicit_euler\", \"backward_euler\", \"crank_nicolson\"",
    );
    let src = edit(
        "integrator = \"crank_nicolson\"",
        "integrator = \"explicit_euler\"",
    );
    refused(
        &src,
        line_of(&src, "solver = "),
        "solver",
        "only used by the implicit integrators",
    );
    let src = edit("tolerance = 1e-8", "tolerance = 2.0");
    refused(
        &src,
        line_of(&src, "tolerance = 2"),
        "tolerance",
        "must lie in (0, 1)",
    );
    let src = edit("chebyshev4", "chebyshev99");
    refused(
        &src,
        line_of(&src, "chebyshev99"),
        "preconditioner",
        "\"chebyshevM\" with M in 1..=16",
    );
    let src = edit("initial_temperature = 300.0", "initial_temperature = -3.0");
    refused(
        &src,
        line_of(&src, "initial_temperature"),
        "initial_temperature",
        "absolute temperature in K",
    );
    let src = edit("temperature = 350.0", "temperature = 0.0");
    refused(
        &src,
        line_of(&src, "temperature = 0.0"),
        "temperature",
        "finite and > 0, got 0",
    );
    let src = edit(
        "softening_temperature = 900.0",
        "softening_temperature = 250.0",
    );
    refused(
        &src,
        line_of(&src, "softening_temperature"),
        "softening_temperature",
        "must be above initial_temperature = 300 K",
    );
    let src = edit("expansion = 1.2e-5", "expansion = -1.0");
    refused(
        &src,
        line_of(&src, "expansion"),
        "expansion",
        "finite and ≥ 0",
    );
    let src = edit(
        "conductivity_slope = -1e-3",
        "conductivity_slope = -0.02\nreference_temperature = 200.0",
    );
    refused(
        &src,
        line_of(&src, "conductivity_slope"),
        "conductivity_slope",
        "≤ 0 at the initial temperature 300 K",
    );
    let src = edit("profile_bins = 8\n", "");
    refused(
        &src,
        line_of(&src, "[thermal]"),
        "profile_bins",
        "required key is missing",
    );
}

#[test]
fn refuses_names_that_do_not_resolve_and_duplicates() {
    let src = edit(
        "material = \"oxide\"\nconductivity",
        "material = \"oxyde\"\nconductivity",
    );
    refused(
        &src,
        line_of(&src, "oxyde"),
        "material",
        "did you mean \"oxide\"?",
    );
    let src = edit(
        "group = \"wall\"\ntemperature",
        "group = \"wal\"\ntemperature",
    );
    refused(
        &src,
        line_of(&src, "\"wal\""),
        "group",
        "group \"wal\" is not defined",
    );
    let src = edit(
        "monitor = [\"piece\", \"wall\"]",
        "monitor = [\"piece\", \"nothing\"]",
    );
    refused(
        &src,
        line_of(&src, "monitor"),
        "monitor[1]",
        "neither a solid nor a group",
    );
    let src = edit(
        "monitor = [\"piece\", \"wall\"]",
        "monitor = [\"piece\", \"piece\"]",
    );
    refused(&src, line_of(&src, "monitor"), "monitor[1]", "listed twice");
    // a material without thermal properties
    let src = edit(
        "[[thermal.material]]\nmaterial = \"oxide\"\nconductivity = 2.0\nspecific_heat = 800.0\nconductivity_slope = -1e-3\n",
        "",
    );
    refused(
        &src,
        line_of(&src, "[thermal]"),
        "material",
        "material \"oxide\" has no [[thermal.material]] entry",
    );
    let src = edit(
        "material = \"oxide\"\nconductivity",
        "material = \"steel\"\nconductivity",
    );
    refused(
        &src,
        nth_line_of(&src, "material = \"steel\"", 2),
        "material",
        "already has thermal properties at line",
    );
}

#[test]
fn refuses_bad_coupling_settings() {
    let src = edit("ratio = 5", "ratio = 0");
    refused(
        &src,
        line_of(&src, "ratio = 0"),
        "ratio",
        "must be ≥ 1, got 0",
    );
    let src = edit("ratio = 5", "ratio = 5\nstep = 1e-6");
    refused(
        &src,
        line_of(&src, "step = 1e-6"),
        "step",
        "give ratio or step, not both",
    );
    let src = edit("ratio = 5", "ratio = 3");
    refused(
        &src,
        line_of(&src, "every = 20"),
        "every",
        "must be a multiple of the communication step, coupling.ratio = 3",
    );
    let src = edit("scheme = \"parallel\"", "scheme = \"jacobi\"");
    refused(
        &src,
        line_of(&src, "jacobi"),
        "scheme",
        "must be one of \"sequential\", \"parallel\"",
    );
    let start = COUPLED.find("[thermal]").unwrap();
    let end = COUPLED.find("[coupling]").unwrap();
    let src = format!("{}{}", &COUPLED[..start], &COUPLED[end..]);
    refused(
        &src,
        line_of(&src, "[coupling]"),
        "coupling",
        "needs a [thermal] section",
    );
}

#[test]
fn friction_output_needs_its_three_keys() {
    let src = edit(
        "every = 20",
        "every = 20\nfriction_group = \"wall\"\nnormal_axis = \"z\"\nsliding_axis = \"x\"",
    );
    let s = parse(&src, "c.toml").unwrap();
    assert_eq!(
        s.output.friction,
        Some(Friction {
            group: 1,
            normal_axis: 2,
            sliding_axis: 0
        })
    );
    let src = edit(
        "every = 20",
        "every = 20\nfriction_group = \"wall\"\nnormal_axis = \"z\"",
    );
    refused(
        &src,
        line_of(&src, "[output]"),
        "sliding_axis",
        "needs friction_group, normal_axis and sliding_axis",
    );
    let src = edit(
        "every = 20",
        "every = 20\nfriction_group = \"wall\"\nnormal_axis = \"z\"\nsliding_axis = \"z\"",
    );
    refused(
        &src,
        line_of(&src, "sliding_axis"),
        "sliding_axis",
        "must differ from normal_axis",
    );
}
