//! "Did you mean" hints for misspelt keys, choices and names.

/// Levenshtein distance.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The entry of `allowed` closest to `word`, if it is close enough to be a typo.
pub(crate) fn closest<'b>(word: &str, allowed: &[&'b str]) -> Option<&'b str> {
    if word.len() > 64 {
        return None;
    }
    allowed
        .iter()
        .filter(|a| a.len() <= 64)
        .map(|a| (distance(word, a), *a))
        .min_by_key(|(d, _)| *d)
        .filter(|(d, a)| *d <= 2 || (*d <= 3 && a.chars().count() > 8))
        .map(|(_, a)| a)
}

/// A hint naming the closest of `allowed`, and the list of them.
pub(crate) fn expected_one_of(word: &str, allowed: &[&str]) -> String {
    let list = allowed
        .iter()
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(", ");
    match closest(word, allowed) {
        Some(a) => format!("did you mean '{a}'? (expected one of {list})"),
        None => format!("expected one of {list}"),
    }
}
