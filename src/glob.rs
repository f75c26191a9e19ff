//! Name patterns: `*` matches any run of characters. Shared by the objects an idManifest
//! names ([`crate::exr::IdManifest::ids`]) and those a string-vector manifest names
//! ([`crate::ops::manifest_ids`]).

/// True when `text` matches `pattern`, whose `*` matches any run of characters.
pub(crate) fn glob(pattern: &str, text: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == text;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !text.starts_with(first) || text.len() < first.len() + last.len() || !text.ends_with(last) {
        return false;
    }
    let mut rest = &text[first.len()..text.len() - last.len()];
    for middle in &parts[1..parts.len() - 1] {
        match rest.find(middle) {
            Some(i) => rest = &rest[i + middle.len()..],
            None => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::glob;

    #[test]
    fn wildcards_match_runs_of_characters() {
        assert!(glob("circle/*", "circle/small,green"));
        assert!(glob("*green", "circle/small,green"));
        assert!(glob("*/small,*", "circle/small,green"));
        assert!(glob("circle/small,green", "circle/small,green"));
        assert!(!glob("circle/small", "circle/small,green"));
        assert!(!glob("blob/*", "circle/small,green"));
        assert!(!glob("*x*", "circle"));
        assert!(glob("*", ""));
        assert!(!glob("ab*ba", "aba"), "the ends may not overlap");
    }
}
