//! `[[stop.when]]`: the conditions read into their specs, and the refusals
//! (unknown kind, a key of another kind, a missing one, limits, names, no
//! end_time beside them), each at its line and key.

use super::tests::{edit, line_of, refused};
use super::*;
use crate::stops::{Combine, WhenSpec};

fn with(when: &str) -> String {
    edit("end_time = 1.0\n", &format!("end_time = 1.0\n{when}"))
}

#[test]
fn conditions_are_read_with_their_keys_and_names() {
    let src = with(
        "combine = \"all\"\n[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1e-9\nwindow = 0.01\n\
         [[stop.when]]\nkind = \"force_drop\"\ngroup = \"wall\"\naxis = \"z\"\nfraction = 0.5\nafter = 0.1\n\
         [[stop.when]]\nkind = \"fragments\"\nsolid = \"piece\"\ncount = 2\n",
    );
    let s = parse(&src, "t.toml").unwrap();
    assert_eq!(s.stop.combine, Combine::All);
    assert_eq!(
        s.stop.when,
        [
            WhenSpec {
                kind: "kinetic_energy",
                below: Some(1e-9),
                window: Some(0.01),
                ..WhenSpec::default()
            },
            WhenSpec {
                kind: "force_drop",
                after: 0.1,
                group: Some(1),
                axis: Some(2),
                fraction: Some(0.5),
                ..WhenSpec::default()
            },
            WhenSpec {
                kind: "fragments",
                solid: Some(0),
                count: Some(2),
                ..WhenSpec::default()
            },
        ]
    );
}

#[test]
fn refuses_bad_conditions_at_their_key() {
    let src = with("[[stop.when]]\nkind = \"kinetic_enrgy\"\nbelow = 1.0\n");
    refused(
        &src,
        line_of(&src, "kinetic_enrgy"),
        "kind",
        "did you mean \"kinetic_energy\"",
    );
    let src = with("[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1.0\nfraction = 0.5\n");
    refused(
        &src,
        line_of(&src, "fraction = 0.5"),
        "fraction",
        "does not apply to kind \"kinetic_energy\" (its keys: below, window, after)",
    );
    let src = with("[[stop.when]]\nkind = \"force_drop\"\ngroup = \"wall\"\n");
    refused(
        &src,
        line_of(&src, "[[stop.when]]"),
        "fraction",
        "required key of kind \"force_drop\"",
    );
    let src = with("[[stop.when]]\nkind = \"force_drop\"\ngroup = \"wall\"\nfraction = 1.5\n");
    refused(
        &src,
        line_of(&src, "fraction = 1.5"),
        "fraction",
        "must be in (0, 1), got 1.5",
    );
    let src = with("[[stop.when]]\nkind = \"force_drop\"\ngroup = \"wal\"\nfraction = 0.5\n");
    refused(
        &src,
        line_of(&src, "\"wal\""),
        "group",
        "did you mean \"wall\"",
    );
    let src = with("[[stop.when]]\nkind = \"fragments\"\nsolid = \"piece\"\ncount = 1\n");
    refused(&src, line_of(&src, "count = 1"), "count", "must be ≥ 2");
    let src = with("[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = -1.0\n");
    refused(&src, line_of(&src, "below = -1.0"), "below", "must be > 0");
    let src = with("[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1.0\nwhen = 2\n");
    refused(&src, line_of(&src, "when = 2"), "when", "unknown key");
    let src = with("combine = \"some\"\n[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1.0\n");
    refused(
        &src,
        line_of(&src, "combine"),
        "combine",
        "\"any\" or \"all\"",
    );
    // a limit beside the conditions
    let src = edit(
        "end_time = 1.0\n",
        "[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1.0\n",
    );
    refused(
        &src,
        line_of(&src, "[stop]"),
        "end_time",
        "needs end_time or steps beside it",
    );
}

#[test]
fn a_series_takes_above_or_below_of_any_sign() {
    let src = with(
        "[[stop.when]]\nkind = \"series\"\nseries = \"friction_coefficient\"\nbelow = -0.5\ncolumn = 2\n",
    );
    let s = parse(&src, "t.toml").unwrap();
    assert_eq!(s.stop.when[0].below, Some(-0.5));
    assert_eq!(s.stop.when[0].column, Some(2));
    let src = with("[[stop.when]]\nkind = \"series\"\nseries = \"x\"\nbelow = 1.0\nabove = 2.0\n");
    refused(&src, line_of(&src, "above = 2.0"), "above", "both given");
    let src = with("[[stop.when]]\nkind = \"series\"\nseries = \"x\"\n");
    refused(
        &src,
        line_of(&src, "[[stop.when]]"),
        "above",
        "give above or below",
    );
    let src = with("[[stop.when]]\nkind = \"series\"\nseries = \"x\"\nabove = 1.0\ncolumn = 0\n");
    refused(&src, line_of(&src, "column = 0"), "column", "must be ≥ 1");
}

#[test]
fn refuses_the_out_of_plane_axis_in_2d() {
    let src = with(
        "[[stop.when]]\nkind = \"force_drop\"\ngroup = \"wall\"\naxis = \"y\"\nfraction = 0.5\n",
    )
    .replace("dimension = 3", "dimension = 2");
    refused(
        &src,
        line_of(&src, "axis = \"y\""),
        "axis",
        "out of the plane",
    );
}
