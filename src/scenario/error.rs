//! Errors that name the file, the line and column, the field and the fix.
//!
//! Every error about the content of a file reads
//! `FILE:LINE:COLUMN: field `PATH`: WHAT IS WRONG (fix: WHAT TO DO)`. The position is that
//! of the offending value in the TOML text (or, for a missing field, of the table that
//! lacks it); it is found with [`Locator`], an index of the document's spans.
use std::fmt;
use std::ops::Range;
use thiserror::Error;

/// Why a scenario file cannot be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    Io {
        /// The file.
        file: String,
        /// What happened.
        source: std::io::Error,
    },
    /// The TOML is malformed, or a field is unknown, missing or of the wrong type.
    Syntax {
        /// The file.
        file: String,
        /// Line (1-based; 0 when unknown).
        line: usize,
        /// Column in characters (1-based; 0 when unknown).
        column: usize,
        /// The field path, e.g. `bodies\[1\].shape.radius` (empty when the TOML itself is
        /// malformed and no field can be named).
        field: String,
        /// What the parser found and expected, and the fix.
        message: String,
    },
    /// A value makes no physical or logical sense.
    Invalid {
        /// The file.
        file: String,
        /// The field path, e.g. `bodies\[1\].shape.radius`.
        field: String,
        /// What is wrong and how to fix it.
        message: String,
        /// Line (1-based; 0 when unknown, e.g. for a scenario built without its text).
        line: usize,
        /// Column in characters (1-based; 0 when unknown).
        column: usize,
    },
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = |f: &mut fmt::Formatter<'_>, file: &str, line: usize, column: usize| {
            if line > 0 {
                write!(f, "{file}:{line}:{column}: ")
            } else {
                write!(f, "{file}: ")
            }
        };
        match self {
            Self::Io { file, source } => write!(f, "{file}: cannot read: {source}"),
            Self::Syntax {
                file,
                line,
                column,
                field,
                message,
            } => {
                at(f, file, *line, *column)?;
                if !field.is_empty() {
                    write!(f, "field `{field}`: ")?;
                }
                write!(f, "{message}")
            }
            Self::Invalid {
                file,
                field,
                message,
                line,
                column,
            } => {
                at(f, file, *line, *column)?;
                write!(f, "field `{field}`: {message}")
            }
        }
    }
}

impl ScenarioError {
    /// An [`ScenarioError::Invalid`] error without a position (fill it in with
    /// [`ScenarioError::located`]); `message` should end with `(fix: ...)`.
    pub fn invalid(
        file: impl Into<String>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            file: file.into(),
            field: field.into(),
            message: message.into(),
            line: 0,
            column: 0,
        }
    }

    /// The field path the error is about (empty for I/O and malformed TOML).
    pub fn field(&self) -> &str {
        match self {
            Self::Io { .. } => "",
            Self::Syntax { field, .. } | Self::Invalid { field, .. } => field,
        }
    }

    /// The (line, column) of the error, 1-based, when known.
    pub fn position(&self) -> Option<(usize, usize)> {
        match self {
            Self::Syntax { line, column, .. } | Self::Invalid { line, column, .. } if *line > 0 => {
                Some((*line, *column))
            }
            _ => None,
        }
    }

    /// Fills in the line and column of an [`ScenarioError::Invalid`] error from the
    /// scenario's text (the innermost part of the field path that the text contains).
    pub fn located(mut self, text: &str) -> Self {
        if let Self::Invalid {
            field,
            line,
            column,
            ..
        } = &mut self
        {
            if *line == 0 {
                if let Some(loc) = Locator::new(text) {
                    if let Some(span) = loc.span_of(field) {
                        (*line, *column) = line_column(text, span.start);
                    }
                }
            }
        }
        self
    }

    /// Turns a TOML deserialisation error into a [`ScenarioError::Syntax`] with the
    /// position, the field path and a fix.
    pub fn from_toml(e: &toml::de::Error, text: &str, file: &str) -> Self {
        let raw = e.message().trim_end().to_string();
        let span = e.span();
        let (line, column) = span
            .as_ref()
            .map(|s| line_column(text, s.start))
            .unwrap_or((0, 0));
        let malformed = toml::de::DeTable::parse(text).is_err();
        let mut field = match &span {
            Some(s) => Locator::recovered(text).path_at(s.start),
            None => String::new(),
        };
        let sane = |c: char| c.is_ascii_alphanumeric() || "_-.[]".contains(c);
        if !field.chars().all(sane) {
            field.clear();
        }
        let quoted = |prefix: &str| -> Option<String> {
            let rest = raw.strip_prefix(prefix)?;
            let rest = rest.strip_prefix('`')?;
            Some(rest[..rest.find('`')?].to_string())
        };
        let fix = if let Some(name) = quoted("missing field ") {
            // The span is that of the table that lacks the field.
            let table = span
                .as_ref()
                .map(|s| Locator::recovered(text).path_of_value(s))
                .unwrap_or_default();
            field = join(&table, &name);
            format!(
                "add `{name} = ...` to this table; see scenarios/index_finger.toml for the format"
            )
        } else if let Some(name) = quoted("unknown field ") {
            if field.rsplit(['.', '[']).next() != Some(name.as_str()) {
                field = join(&field, &name);
            }
            "remove the field or correct its spelling to one of the expected names".to_string()
        } else if raw.starts_with("unknown variant") {
            "use one of the expected names".to_string()
        } else if raw.starts_with("invalid type") || raw.starts_with("invalid value") {
            "give a value of the expected type".to_string()
        } else if raw.starts_with("expected") {
            "give a value of the expected form".to_string()
        } else if raw.starts_with("invalid length") {
            "give exactly as many entries as expected".to_string()
        } else if raw.starts_with("duplicate") {
            let key = span
                .as_ref()
                .and_then(|s| text.get(s.clone()))
                .map(|k| {
                    k.trim()
                        .trim_matches(['"', '\'', '[', ']'])
                        .trim()
                        .to_string()
                })
                .unwrap_or_default();
            if !key.is_empty() && !key.contains(['\n', '.']) && key.len() < 64 {
                field = join(&field, &key);
            }
            "give each key once: remove or rename the repeated one".to_string()
        } else if malformed {
            "correct the TOML syntax at this position (see https://toml.io)".to_string()
        } else {
            "correct the value".to_string()
        };
        Self::Syntax {
            file: file.to_string(),
            line,
            column,
            field,
            message: format!("{raw} (fix: {fix})"),
        }
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// 1-based line and column (in characters) of a byte offset into `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, text[start..offset].chars().count() + 1)
}

/// Where each field of a TOML document is: the byte spans of every key and value,
/// by field path (`bodies\[1\].shape.radius`).
#[derive(Clone, Debug, Default)]
pub struct Locator {
    /// (path, key span, value span), outer fields first.
    entries: Vec<(String, Option<Range<usize>>, Range<usize>)>,
    /// (path, start) of every table with a `[header]` or `[\[header\]]`.
    headers: Vec<(String, usize)>,
}

impl Locator {
    /// Indexes `text`; None when it is not valid TOML.
    pub fn new(text: &str) -> Option<Self> {
        let doc = toml::de::DeTable::parse(text).ok()?;
        let mut loc = Self::default();
        loc.table("", doc.get_ref());
        loc.find_headers(text);
        Some(loc)
    }

    /// Indexes as much of `text` as the parser recovers (for malformed TOML).
    pub fn recovered(text: &str) -> Self {
        let (doc, _) = toml::de::DeTable::parse_recoverable(text);
        let mut loc = Self::default();
        loc.table("", doc.get_ref());
        loc.find_headers(text);
        loc
    }

    fn find_headers(&mut self, text: &str) {
        // A `[header]` starts its line, and what follows the brackets is a key (an array
        // value on its own line starts with a number, string, table or array). The line
        // starts are indexed once, so that a long one-line array stays linear.
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let is_header = |start: usize| {
            let Some(after) = text.get(start..) else {
                return false;
            };
            let line = line_starts[line_starts.partition_point(|&s| s <= start) - 1];
            let line_start = text.get(line..start).is_some_and(|l| l.trim().is_empty());
            let rest = after.trim_start_matches('[').trim_start();
            line_start
                && after.starts_with('[')
                && !rest.starts_with(|c: char| c.is_ascii_digit() || "-+\"'{[]".contains(c))
        };
        self.headers = self
            .entries
            .iter()
            .filter(|(_, _, v)| is_header(v.start))
            .map(|(p, _, v)| (p.clone(), v.start))
            .collect();
    }

    /// The path of the table or value whose span is exactly `span` (the root: empty).
    pub fn path_of_value(&self, span: &Range<usize>) -> String {
        self.entries
            .iter()
            .rev()
            .find(|(_, _, v)| v == span)
            .map(|(p, _, _)| p.clone())
            .unwrap_or_default()
    }

    fn table(&mut self, path: &str, t: &toml::de::DeTable<'_>) {
        for (k, v) in t.iter() {
            let p = join(path, k.get_ref());
            self.entries.push((p.clone(), Some(k.span()), v.span()));
            self.value(&p, v.get_ref());
        }
    }

    fn value(&mut self, path: &str, v: &toml::de::DeValue<'_>) {
        match v {
            toml::de::DeValue::Table(t) => self.table(path, t),
            toml::de::DeValue::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    self.entries.push((p.clone(), None, x.span()));
                    self.value(&p, x.get_ref());
                }
            }
            _ => {}
        }
    }

    /// The span of `path`, or of its longest prefix that the document holds.
    pub fn span_of(&self, path: &str) -> Option<Range<usize>> {
        let mut p = path.to_string();
        loop {
            if let Some((_, _, span)) = self.entries.iter().find(|(q, _, _)| *q == p) {
                return Some(span.clone());
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// The path of the innermost field whose key or value contains the byte `offset`.
    pub fn path_at(&self, offset: usize) -> String {
        let mut best: Option<(&str, usize)> = None;
        for (p, key, value) in &self.entries {
            for span in key.iter().chain(std::iter::once(value)) {
                let inside = span.start <= offset && (offset < span.end || span.is_empty());
                if inside && best.is_none_or(|(_, len)| span.len() <= len) {
                    best = Some((p, span.len()));
                }
            }
        }
        // Between the entries of a [table], the table whose header comes last before.
        let header = self
            .headers
            .iter()
            .filter(|(_, start)| *start <= offset)
            .max_by_key(|(_, start)| *start);
        let best_start = best.and_then(|(p, _)| {
            self.entries
                .iter()
                .find(|(q, _, _)| q == p)
                .map(|(_, k, v)| k.as_ref().map_or(v.start, |k| k.start))
        });
        match (best, header) {
            (None, Some((h, _))) => h.clone(),
            (Some(_), Some((h, start))) if best_start.is_some_and(|b| *start > b) => h.clone(),
            (Some((p, _)), _) => p.to_string(),
            (None, None) => String::new(),
        }
    }
}
