//! fmuResourceLocation, a `file:` URI, as a path.

use super::error::UriError;
use std::path::PathBuf;

/// Turns fmuResourceLocation, a `file:` URI (`file:///path/to/resources/`,
/// `file:/path`, `file://localhost/path`, percent-encoded, trailing slash
/// optional), into a path without trailing slash. Refused: another scheme, a
/// remote host, a relative or empty path, a bad or NUL percent-escape.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, UriError> {
    let not_file = || UriError::NotFile(uri.to_string());
    let (scheme, rest) = uri.split_once(':').ok_or_else(not_file)?;
    if !scheme.eq_ignore_ascii_case("file") {
        return Err(not_file());
    }
    let path = match rest.strip_prefix("//") {
        Some(after) => {
            let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(UriError::RemoteHost {
                    uri: uri.to_string(),
                    host: host.to_string(),
                });
            }
            path
        }
        None => rest,
    };
    if !path.starts_with('/') {
        return Err(UriError::NotAbsolute(uri.to_string()));
    }
    let mut bytes = Vec::with_capacity(path.len());
    let raw = path.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%' {
            let hex = raw
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| UriError::BadEscape {
                    uri: uri.to_string(),
                    at: i,
                })?;
            if hex == 0 {
                return Err(UriError::Nul(uri.to_string()));
            }
            bytes.push(hex);
            i += 3;
        } else {
            bytes.push(raw[i]);
            i += 1;
        }
    }
    while bytes.len() > 1 && bytes.last() == Some(&b'/') {
        bytes.pop();
    }
    bytes_to_path(bytes, uri)
}

#[cfg(unix)]
fn bytes_to_path(bytes: Vec<u8>, _uri: &str) -> Result<PathBuf, UriError> {
    use std::os::unix::ffi::OsStringExt;
    Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn bytes_to_path(bytes: Vec<u8>, uri: &str) -> Result<PathBuf, UriError> {
    let s = String::from_utf8(bytes).map_err(|_| UriError::NotUtf8(uri.to_string()))?;
    // file:///C:/dir → C:/dir
    let b = s.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Ok(PathBuf::from(&s[1..]));
    }
    Ok(PathBuf::from(s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn file_uris_become_paths() {
        let ok = |uri: &str| file_uri_to_path(uri).unwrap();
        assert_eq!(
            ok("file:///tmp/fmu/resources/"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(
            ok("file:///tmp/fmu/resources"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(
            ok("file:/tmp/fmu/resources//"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(ok("FILE://localhost/tmp/x"), Path::new("/tmp/x"));
        assert_eq!(
            ok("file:///tmp/a%20b/%25c%C3%A9"),
            Path::new("/tmp/a b/%cé")
        );
        assert_eq!(ok("file:///"), Path::new("/"));
        for (bad, why) in [
            ("/tmp/fmu/resources", "not a file:// URI"),
            ("http://host/x", "not a file:// URI"),
            ("file://server/share/x", "names the host 'server'"),
            ("file:relative/x", "no absolute path"),
            ("file://", "no absolute path"),
            ("file:///tmp/%zz", "bad percent-escape"),
            ("file:///tmp/%2", "bad percent-escape"),
            ("file:///tmp/%00x", "NUL"),
        ] {
            let e = file_uri_to_path(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
