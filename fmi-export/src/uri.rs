//! `fmuResourceLocation`: a `file:` URI, possibly percent-encoded, or NULL.

use crate::Error;
use std::path::PathBuf;

/// Decode a resource location URI into a directory path.
///
/// Accepts `file:///a/b%20c/resources`, `file:/a/b/resources` and
/// `file://localhost/...`; anything else is an error that says why.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, Error> {
    let url = url::Url::parse(uri).map_err(|source| Error::NotAUri { uri: uri.to_string(), source })?;
    if url.scheme() != "file" {
        return Err(Error::NotAFileUri { uri: uri.to_string() });
    }
    url.to_file_path().map_err(|()| Error::NotALocalPath { uri: uri.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_encoded_uri_is_decoded() {
        let p = resource_dir_from_uri("file:///tmp/my%20fmu/resources").unwrap();
        assert_eq!(p, PathBuf::from("/tmp/my fmu/resources"));
    }

    #[test]
    fn short_and_localhost_forms() {
        assert_eq!(resource_dir_from_uri("file:/tmp/r").unwrap(), PathBuf::from("/tmp/r"));
        assert_eq!(resource_dir_from_uri("file://localhost/tmp/r").unwrap(), PathBuf::from("/tmp/r"));
    }

    #[test]
    fn other_schemes_are_refused() {
        let e = resource_dir_from_uri("http://example.org/r").unwrap_err();
        assert!(matches!(&e, Error::NotAFileUri { uri } if uri == "http://example.org/r"), "{e:?}");
        assert_eq!(e.to_string(), "resource location `http://example.org/r` is not a file: URI");
        let e = resource_dir_from_uri("not a uri").unwrap_err();
        assert!(matches!(e, Error::NotAUri { .. }), "{e:?}");
        assert!(e.to_string().starts_with("resource location `not a uri` is not a URI: "), "{e}");
    }
}
