//! From a folder, a `%0Nd` pattern or a glob to an ordered list of image files.

use std::cmp::Ordering;
use std::path::{Path, PathBuf};

use super::IMAGE_EXTENSIONS;
use crate::VisionError;

fn is_image(p: &Path) -> bool {
    p.is_file()
        && p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Natural order of file names: runs of digits compare as numbers (`img2` < `img10`).
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a.as_bytes(), b.as_bytes());
    loop {
        match (a.first(), b.first()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(x), Some(y)) if x.is_ascii_digit() && y.is_ascii_digit() => {
                let na = a.iter().take_while(|c| c.is_ascii_digit()).count();
                let nb = b.iter().take_while(|c| c.is_ascii_digit()).count();
                let (da, db) = (trim_zeros(&a[..na]), trim_zeros(&b[..nb]));
                let ord = da
                    .len()
                    .cmp(&db.len())
                    .then_with(|| da.cmp(db))
                    .then(na.cmp(&nb));
                if ord != Ordering::Equal {
                    return ord;
                }
                a = &a[na..];
                b = &b[nb..];
            }
            (Some(x), Some(y)) => {
                if x != y {
                    return x.cmp(y);
                }
                a = &a[1..];
                b = &b[1..];
            }
        }
    }
}

fn trim_zeros(d: &[u8]) -> &[u8] {
    let k = d.iter().take_while(|&&c| c == b'0').count();
    &d[k.min(d.len().saturating_sub(1))..]
}

fn sort_naturally(files: &mut [PathBuf]) {
    files.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
}

fn list(dir: &Path) -> Result<Vec<PathBuf>, VisionError> {
    let entries = std::fs::read_dir(dir).map_err(|source| VisionError::SequenceList {
        path: dir.to_path_buf(),
        source,
    })?;
    Ok(entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
}

/// A printf-style `%d` / `%0Nd` in a file name: the text before, the zero-padded width (0 when
/// not padded) and the text after.
fn split_printf(spec: &str, name: &str) -> Result<(String, usize, String), VisionError> {
    let bad = |reason: &str| VisionError::SequencePattern {
        spec: spec.to_string(),
        reason: reason.to_string(),
    };
    let at = name.find('%').ok_or_else(|| bad("no % in the file name"))?;
    let rest = &name[at + 1..];
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    let after = &rest[digits.len()..];
    let Some(suffix) = after.strip_prefix('d') else {
        return Err(bad("expected %d or %0Nd (e.g. image%04d.pgm)"));
    };
    if suffix.contains('%') {
        return Err(bad("only one %d is allowed"));
    }
    let width = if digits.is_empty() {
        0
    } else {
        digits
            .parse()
            .map_err(|_| bad("the width of %0Nd is not a number"))?
    };
    Ok((name[..at].to_string(), width, suffix.to_string()))
}

/// The image files `spec` names, in sequence order.
pub fn resolve(spec: &str) -> Result<Vec<PathBuf>, VisionError> {
    let path = Path::new(spec);
    if path.is_dir() {
        let mut files: Vec<PathBuf> = list(path)?.into_iter().filter(|p| is_image(p)).collect();
        sort_naturally(&mut files);
        return Ok(files);
    }
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if name.contains('%') {
        let (prefix, width, suffix) = split_printf(spec, name)?;
        let mut indexed: Vec<(u64, PathBuf)> = list(&dir)?
            .into_iter()
            .filter_map(|p| {
                let n = p.file_name()?.to_str()?;
                let digits = n
                    .strip_prefix(prefix.as_str())?
                    .strip_suffix(suffix.as_str())?;
                let ok = !digits.is_empty()
                    && digits.bytes().all(|c| c.is_ascii_digit())
                    && (width == 0 || digits.len() == width);
                ok.then(|| Some((digits.parse().ok()?, p.clone())))?
            })
            .filter(|(_, p)| is_image(p))
            .collect();
        indexed.sort_by_key(|(i, _)| *i);
        let run = indexed
            .windows(2)
            .position(|w| w[1].0 != w[0].0 + 1)
            .map_or(indexed.len(), |k| k + 1);
        return Ok(indexed.into_iter().take(run).map(|(_, p)| p).collect());
    }
    if name.contains(['*', '?', '[']) {
        let paths = glob::glob(spec).map_err(|e| VisionError::SequencePattern {
            spec: spec.to_string(),
            reason: format!("bad glob: {e}"),
        })?;
        let mut files: Vec<PathBuf> = paths
            .filter_map(Result::ok)
            .filter(|p| is_image(p))
            .collect();
        sort_naturally(&mut files);
        return Ok(files);
    }
    if is_image(path) {
        return Ok(vec![path.to_path_buf()]);
    }
    Err(VisionError::SequenceList {
        path: path.to_path_buf(),
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "not a folder, an image file, a %d pattern or a glob",
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order_compares_numbers_by_value() {
        let mut names = vec!["img10.png", "img2.png", "img1.png", "img02.png", "a.png"];
        names.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(
            names,
            ["a.png", "img1.png", "img2.png", "img02.png", "img10.png"]
        );
    }

    #[test]
    fn printf_patterns_split_into_prefix_width_suffix() {
        let (p, w, s) = split_printf("x", "image%04d.pgm").unwrap();
        assert_eq!((p.as_str(), w, s.as_str()), ("image", 4, ".pgm"));
        let (_, w, _) = split_printf("x", "f%d.png").unwrap();
        assert_eq!(w, 0);
        assert!(split_printf("x", "f%s.png").is_err());
        assert!(split_printf("x", "f%d_%d.png").is_err());
    }
}
