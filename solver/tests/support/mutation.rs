//! Garbles TOML text the way a script with a typo would: a number, a key or a
//! value's type replaced, a line dropped or doubled, stray characters, the text
//! cut short. Shared by the scene and sweep-file proptests.

use proptest::prelude::*;

/// One edit: what to do, where (an index taken modulo the candidates) and with
/// what (an index into the replacement lists).
#[derive(Debug, Clone, Copy)]
pub struct Mutation {
    kind: u8,
    place: u32,
    choice: u32,
}

impl Arbitrary for Mutation {
    type Parameters = ();
    type Strategy = BoxedStrategy<Self>;

    fn arbitrary_with(_: ()) -> Self::Strategy {
        (0u8..8, any::<u32>(), any::<u32>()).prop_map(|(kind, place, choice)| Mutation { kind, place, choice }).boxed()
    }
}

/// Numbers at the edges: zero, negative, huge, tiny, not finite, past the
/// integer types, fractional where an integer is wanted.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "-0.0",
    "0.5",
    "3",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "65536",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "99999999999999999999",
    "1.0e-9",
    "0x10",
    "1_000",
];

/// Values of another type than the key expects.
const VALUES: &[&str] = &[
    "\"text\"",
    "\"\"",
    "true",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0]",
    "[[1.0, 2.0]]",
    "{}",
    "{ a = 1 }",
    "1979-05-27",
    "\"sph\"",
    "\"individual\"",
    "\"density\"",
    "[true, false]",
];

/// Keys that exist somewhere in a scene or sweep file, and some that do not.
const KEYS: &[&str] = &[
    "name",
    "kind",
    "min",
    "max",
    "periodic",
    "particles",
    "particles_across",
    "radius",
    "density",
    "pressure",
    "velocity",
    "jitter",
    "seed",
    "scheme",
    "enabled",
    "temperature",
    "sound_speed",
    "gamma",
    "strength",
    "end",
    "dt_max",
    "dt_min",
    "courant",
    "steps",
    "limiter",
    "snapshot_interval",
    "diagnostics_interval",
    "n_av",
    "n_min",
    "n_max",
    "alpha",
    "beta",
    "balsara",
    "base",
    "overrides",
    "resolution",
    "interface",
    "extent",
    "energy",
    "lattice",
    "mode",
    "placement",
    "ramp_time",
    "pitch_angle_deg",
    "endd",
    "Particles",
    "",
];

/// Stray text.
const JUNK: &[&str] = &["=", "[", "]]", "\"", "#", "\n[time]\n", "\n[domain]\n", "\u{0}", "é", ",", "= =", "\t"];

/// Applies the mutations in turn.
pub fn mutate(text: &str, mutations: &[Mutation]) -> String {
    mutations.iter().fold(text.to_string(), |text, m| apply(&text, *m))
}

fn pick<'a>(list: &[&'a str], k: u32) -> &'a str {
    list[k as usize % list.len()]
}

fn apply(text: &str, m: Mutation) -> String {
    match m.kind {
        0 | 1 => replace_span(text, &number_spans(text), m.place, pick(NUMBERS, m.choice)),
        2 => replace_span(text, &key_spans(text), m.place, pick(KEYS, m.choice)),
        3 => replace_span(text, &value_spans(text), m.place, pick(VALUES, m.choice)),
        4 => edit_line(text, m.place, |_| String::new()),
        5 => edit_line(text, m.place, |line| format!("{line}\n{line}")),
        6 => {
            let at = char_boundary(text, m.place as usize % (text.len() + 1));
            format!("{}{}{}", &text[..at], pick(JUNK, m.choice), &text[at..])
        }
        _ => text[..char_boundary(text, m.place as usize % (text.len() + 1))].to_string(),
    }
}

fn char_boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn replace_span(text: &str, spans: &[(usize, usize)], place: u32, with: &str) -> String {
    match spans.get(place as usize % spans.len().max(1)) {
        Some(&(a, b)) => format!("{}{with}{}", &text[..a], &text[b..]),
        None => text.to_string(),
    }
}

fn edit_line(text: &str, place: u32, edit: impl Fn(&str) -> String) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return text.to_string();
    }
    let k = place as usize % lines.len();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    out[k] = edit(lines[k]);
    out.join("\n")
}

/// Byte ranges of the numbers outside comments.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let bytes = code.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let starts =
                bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
            let inside_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
            if starts && !inside_word {
                let mut j = i + 1;
                while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || b".+-_".contains(&bytes[j])) {
                    j += 1;
                }
                spans.push((offset + i, offset + j));
                i = j;
            } else {
                i += 1;
            }
        }
        offset += line.len();
    }
    spans
}

/// Byte ranges of the keys (left of `=` on a line).
fn key_spans(text: &str) -> Vec<(usize, usize)> {
    line_parts(text).into_iter().map(|(start, eq, _)| (start, eq)).collect()
}

/// Byte ranges of the values (right of `=` on a line, before a comment).
fn value_spans(text: &str) -> Vec<(usize, usize)> {
    line_parts(text).into_iter().map(|(_, eq, end)| (eq + 1, end)).collect()
}

/// (start of the key, the `=`, end of the value) of every `key = value` line.
fn line_parts(text: &str) -> Vec<(usize, usize, usize)> {
    let mut parts = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("").trim_end();
        if let Some(eq) = code.find('=') {
            let start = code.len() - code.trim_start().len();
            if eq > start {
                parts.push((offset + start, offset + eq, offset + code.len()));
            }
        }
        offset += line.len();
    }
    parts
}
