//! Where each value of a TOML document sits, so that errors found after parsing can still
//! name a line and a column.

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// One key or array element of the document: its dotted path (`obstacle[2].polygon[0]`), the
/// byte range of its key (for table entries) and of its value.
#[derive(Clone, Debug)]
struct Entry {
    path: String,
    key: Option<Range<usize>>,
    value: Range<usize>,
}

/// An index from field paths to source positions of one TOML document.
#[derive(Clone, Debug, Default)]
pub struct SpanIndex {
    entries: Vec<Entry>,
    line_starts: Vec<usize>,
}

impl SpanIndex {
    /// Indexes `source`; a document that does not parse yields an index with line numbers only.
    pub fn new(source: &str) -> Self {
        let mut index = SpanIndex {
            entries: Vec::new(),
            line_starts: std::iter::once(0)
                .chain(source.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
        };
        if let Ok(table) = DeTable::parse(source) {
            index.walk_table("", table.get_ref());
        }
        index
    }

    fn walk_table(&mut self, prefix: &str, table: &DeTable<'_>) {
        for (key, value) in table.iter() {
            let path = if prefix.is_empty() {
                key.get_ref().to_string()
            } else {
                format!("{prefix}.{}", key.get_ref())
            };
            self.entries.push(Entry {
                path: path.clone(),
                key: Some(key.span()),
                value: value.span(),
            });
            self.walk_value(&path, value.get_ref());
        }
    }

    fn walk_value(&mut self, path: &str, value: &DeValue<'_>) {
        match value {
            DeValue::Table(table) => self.walk_table(path, table),
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let item_path = format!("{path}[{i}]");
                    self.entries.push(Entry {
                        path: item_path.clone(),
                        key: None,
                        value: item.span(),
                    });
                    self.walk_value(&item_path, item.get_ref());
                }
            }
            _ => {}
        }
    }

    /// The byte offset where the value at `path` starts; falls back to the nearest indexed
    /// ancestor (`robot.fov_deg[1]` → `robot.fov_deg` → `robot`), then to the start of the file.
    pub fn offset_of(&self, path: &str) -> usize {
        let mut p = path;
        loop {
            if let Some(e) = self.entries.iter().find(|e| e.path == p) {
                return e.key.as_ref().map_or(e.value.start, |k| k.start);
            }
            match p.rfind(['.', '[']) {
                Some(cut) => p = &p[..cut],
                None => return 0,
            }
        }
    }

    /// The innermost field whose key or value contains `offset`, if any.
    pub fn path_at(&self, offset: usize) -> Option<&str> {
        self.entries
            .iter()
            .filter(|e| {
                e.value.contains(&offset) || e.key.as_ref().is_some_and(|k| k.contains(&offset))
            })
            .min_by_key(|e| e.value.len() + e.key.as_ref().map_or(0, |k| k.len()))
            .map(|e| e.path.as_str())
    }

    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        (line, offset - self.line_starts[line - 1] + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "[robot]\nradius = 0.3\nfov_deg = [-30.0, 30.0]\n\n[[obstacle]]\npolygon = [[0, 0], [1, 0], [1, 1]]\n\n[[obstacle]]\npolygon = [[2, 2], [3, 2], [3, 3]]\n";

    #[test]
    fn nested_array_paths_resolve_to_their_line() {
        let idx = SpanIndex::new(DOC);
        assert_eq!(idx.line_col(idx.offset_of("robot.radius")), (2, 1));
        assert_eq!(idx.line_col(idx.offset_of("obstacle[1].polygon[2]")).0, 9);
        assert_eq!(idx.line_col(idx.offset_of("robot.fov_deg[1]")).0, 3);
    }

    #[test]
    fn unknown_paths_fall_back_to_their_nearest_ancestor() {
        let idx = SpanIndex::new(DOC);
        assert_eq!(idx.line_col(idx.offset_of("robot.missing_field")).0, 1);
        assert_eq!(idx.offset_of("nothing.here"), 0);
    }

    #[test]
    fn offsets_map_back_to_the_innermost_field() {
        let idx = SpanIndex::new(DOC);
        let at = DOC.find("0.3").unwrap();
        assert_eq!(idx.path_at(at), Some("robot.radius"));
    }
}
