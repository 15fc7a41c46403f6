//! The container of a `.vrp`: a tree of sections holding `key = value` strings (§7.1).
//!
//! INI (wxFileConfig: `[a/b/c]` sections, `\ ` escapes spaces) and XML (element path = section
//! path under a `<FluoRender>` root) both parse into one [`Tree`]. Names are stored in FluoRender's
//! XML-normalized form (spaces → `_`, a leading digit prefixed with `_`), so `mem\ swap` in an
//! INI file and `<mem_swap>` in an XML file are the same key, and `[data/volume/0]` is the
//! section `data/volume/_0`. Lookups normalize the asked-for names the same way.

use std::collections::HashMap;
use std::fmt::Write as _;

/// FluoRender's `NormalizeKey` (spaces become `_`; a name starting with a digit gets a `_`
/// prefix), made XML-safe: characters outside `[A-Za-z0-9_.-]` also become `_`, and a name
/// starting with `-` or `.` is prefixed too. FluoRender's own names only change by the first rule.
pub fn normalize(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.') {
        s.insert(0, '_');
    }
    s
}

/// Deepest section path read (FluoRender's are 6 levels deep); deeper ones are refused so that
/// writing them back cannot recurse without bound.
pub const MAX_DEPTH: usize = 64;

/// Joins normalized section components with `/`.
fn join(parts: &[String]) -> String {
    parts.join("/")
}

/// Normalizes a `/`-separated section path (leading and trailing `/` ignored).
pub fn normalize_path(path: &str) -> String {
    let parts: Vec<String> = path
        .split('/')
        .filter(|p| !p.is_empty())
        .map(normalize)
        .collect();
    join(&parts)
}

/// One section: its keys in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// Normalized path (`data/volume/_0`; empty for the root).
    pub path: String,
    /// `(normalized key, raw value)` in file order.
    pub entries: Vec<(String, String)>,
}

/// Sections in file order, with an index by path.
#[derive(Clone, Debug, Default)]
pub struct Tree {
    sections: Vec<Section>,
    index: HashMap<String, usize>,
    /// Every proper ancestor path of a section (a group exists when a sub-group does, as in
    /// wxFileConfig).
    ancestors: std::collections::HashSet<String>,
}

/// Equal when the same sections hold the same keys in the same order; the order of the
/// sections themselves does not matter (FluoRender looks sections up by path; XML lists them
/// nested, INI flat).
impl PartialEq for Tree {
    fn eq(&self, other: &Self) -> bool {
        fn nonempty(t: &Tree) -> Vec<&Section> {
            let mut v: Vec<&Section> = t
                .sections
                .iter()
                .filter(|s| !s.entries.is_empty())
                .collect();
            v.sort_by(|a, b| a.path.cmp(&b.path));
            v
        }
        nonempty(self) == nonempty(other)
    }
}

impl Tree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// The sections in order.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// Whether there is no key at all.
    pub fn is_empty(&self) -> bool {
        self.sections.iter().all(|s| s.entries.is_empty())
    }

    /// Number of keys in all sections.
    pub fn len(&self) -> usize {
        self.sections.iter().map(|s| s.entries.len()).sum()
    }

    fn section_mut(&mut self, norm_path: &str) -> &mut Section {
        let i = match self.index.get(norm_path) {
            Some(&i) => i,
            None => {
                self.sections.push(Section {
                    path: norm_path.to_string(),
                    entries: Vec::new(),
                });
                self.index
                    .insert(norm_path.to_string(), self.sections.len() - 1);
                let mut p = norm_path;
                while let Some(cut) = p.rfind('/') {
                    p = &p[..cut];
                    if !self.ancestors.insert(p.to_string()) {
                        break;
                    }
                }
                self.sections.len() - 1
            }
        };
        &mut self.sections[i]
    }

    /// Makes sure a section exists (keeps empty INI sections such as `[data]`).
    pub fn ensure_section(&mut self, path: &str) {
        let p = normalize_path(path);
        self.section_mut(&p);
    }

    /// Sets `key` in `section` (both normalized here), replacing an earlier value.
    pub fn set(&mut self, section: &str, key: &str, value: impl Into<String>) {
        let p = normalize_path(section);
        let k = normalize(key);
        let v = value.into();
        let s = self.section_mut(&p);
        match s.entries.iter_mut().find(|(ek, _)| *ek == k) {
            Some(e) => e.1 = v,
            None => s.entries.push((k, v)),
        }
    }

    /// The raw value of `key` in `section`.
    pub fn get(&self, section: &str, key: &str) -> Option<&str> {
        let p = normalize_path(section);
        let k = normalize(key);
        self.get_normalized(&p, &k)
    }

    /// The raw value by already-normalized names.
    pub fn get_normalized(&self, path: &str, key: &str) -> Option<&str> {
        let s = &self.sections[*self.index.get(path)?];
        s.entries
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Whether a section exists, itself or through a sub-section.
    pub fn has_section(&self, section: &str) -> bool {
        let p = normalize_path(section);
        self.index.contains_key(&p) || self.ancestors.contains(&p)
    }

    /// Writes the tree as FluoRender 2.34 XML (`<?xml …?>`, root `<FluoRender>`, one element per
    /// section component, keys as leaf elements holding their value).
    pub fn to_xml(&self) -> String {
        #[derive(Default)]
        struct Node {
            name: String,
            keys: Vec<(String, String)>,
            sections: Vec<Node>,
        }
        impl Node {
            fn child(&mut self, name: &str) -> &mut Node {
                let i = match self.sections.iter().position(|c| c.name == name) {
                    Some(i) => i,
                    None => {
                        self.sections.push(Node {
                            name: name.to_string(),
                            ..Node::default()
                        });
                        self.sections.len() - 1
                    }
                };
                &mut self.sections[i]
            }
            // Keys first, then sub-sections: the same text whatever order the sections came in.
            fn write(&self, out: &mut String, depth: usize) {
                let pad = "  ".repeat(depth);
                if self.keys.is_empty() && self.sections.is_empty() {
                    let _ = writeln!(out, "{pad}<{}/>", self.name);
                    return;
                }
                let _ = writeln!(out, "{pad}<{}>", self.name);
                for (k, v) in &self.keys {
                    let e = escape(v);
                    if e.is_empty() {
                        let _ = writeln!(out, "{pad}  <{k}/>");
                    } else {
                        let _ = writeln!(out, "{pad}  <{k}>{e}</{k}>");
                    }
                }
                for c in &self.sections {
                    c.write(out, depth + 1);
                }
                let _ = writeln!(out, "{pad}</{}>", self.name);
            }
        }
        let mut root = Node {
            name: "FluoRender".into(),
            ..Node::default()
        };
        for s in &self.sections {
            if s.entries.is_empty() {
                continue;
            }
            let mut n = &mut root;
            for part in s.path.split('/').filter(|p| !p.is_empty()) {
                n = n.child(&xml_name(part));
            }
            for (k, v) in &s.entries {
                n.keys.push((xml_name(k), v.clone()));
            }
        }
        let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        root.write(&mut out, 0);
        out
    }
}

/// A name that is a valid XML element name: characters outside `[A-Za-z0-9_.-]` become `_`
/// (FluoRender's keys only hold those after normalization).
fn xml_name(n: &str) -> String {
    let mut s: String = n
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || !s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    s
}

fn escape(t: &str) -> String {
    let mut s = String::with_capacity(t.len());
    for c in t.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            // XML parsers turn a bare CR into LF; a character reference keeps it.
            '\r' => s.push_str("&#13;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => {}
            c => s.push(c),
        }
    }
    s
}

/// The container format of a project file (`determineFileType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Container {
    /// wxFileConfig INI (FluoRender ≤ 2.24 and later by choice).
    Ini,
    /// XML (FluoRender 2.34's default).
    Xml,
    /// JSON (written by HEAD on request; not read here).
    Json,
    /// POLE compound file (not read here).
    Pole,
}

/// Detects the container from the text: `<?xml` → XML; `{`/`[`-enclosed → JSON;
/// `POLE Structure Start` → POLE; a `key=value` line → INI.
pub fn sniff(text: &str) -> Option<Container> {
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with("<?xml") || t.starts_with("<FluoRender") {
        return Some(Container::Xml);
    }
    if t.starts_with("POLE Structure Start") {
        return Some(Container::Pole);
    }
    let end = t.trim_end();
    if (t.starts_with('{') && end.ends_with('}'))
        || (t.starts_with('[') && end.ends_with(']') && !end.contains('\n'))
    {
        return Some(Container::Json);
    }
    if t.starts_with('{') {
        return Some(Container::Json);
    }
    if t.lines().any(|l| {
        let l = l.trim();
        !l.starts_with('[') && !l.starts_with(';') && !l.starts_with('#') && l.contains('=')
    }) {
        return Some(Container::Ini);
    }
    None
}

/// A line the INI parser could not read (reported, skipped).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BadLine {
    /// 1-based line number.
    pub line: usize,
    /// The line as written (cut to 200 characters).
    pub text: String,
    /// What is wrong.
    pub why: String,
}

/// Undoes wxFileConfig's escapes in a name: `\ ` → space, `\\` → `\`, `\x` → `x`.
fn unescape_name(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\\' {
            if let Some(n) = it.next() {
                out.push(n);
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Undoes wxFileConfig's value quoting: `"…"` with `\"`, `\\`, `\n`, `\t` escapes; unquoted
/// values are taken as written.
fn unquote_value(s: &str) -> String {
    if s.len() >= 2 && s.starts_with('"') && s.ends_with('"') {
        let inner = &s[1..s.len() - 1];
        let mut out = String::with_capacity(inner.len());
        let mut it = inner.chars();
        while let Some(c) = it.next() {
            if c == '\\' {
                match it.next() {
                    Some('n') => out.push('\n'),
                    Some('t') => out.push('\t'),
                    Some('r') => out.push('\r'),
                    Some(o) => out.push(o),
                    None => out.push('\\'),
                }
            } else {
                out.push(c);
            }
        }
        out
    } else {
        s.to_string()
    }
}

/// Parses wxFileConfig INI text. Lines that are neither a section, a `key=value`, a comment nor
/// blank are returned as [`BadLine`]s and skipped.
pub fn parse_ini(text: &str) -> (Tree, Vec<BadLine>) {
    let mut tree = Tree::new();
    let mut bad = Vec::new();
    let mut section = String::new();
    tree.section_mut("");
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim_start_matches('\u{feff}').trim();
        if line.is_empty() || line.starts_with(';') || line.starts_with('#') {
            continue;
        }
        let mut report = |why: &str| {
            bad.push(BadLine {
                line: i + 1,
                text: line.chars().take(200).collect(),
                why: why.into(),
            })
        };
        if let Some(rest) = line.strip_prefix('[') {
            match rest.rfind(']') {
                Some(end) => {
                    let name = unescape_name(&rest[..end]);
                    let norm = normalize_path(&name);
                    if norm.split('/').count() > MAX_DEPTH {
                        report("a section nested deeper than 64 levels");
                        continue;
                    }
                    section = norm;
                    tree.section_mut(&section);
                }
                None => report("a section header without its closing ']'"),
            }
            continue;
        }
        // The first '=' not escaped by a backslash splits the key from the value.
        let mut split = None;
        let mut esc = false;
        for (p, c) in line.char_indices() {
            if esc {
                esc = false;
            } else if c == '\\' {
                esc = true;
            } else if c == '=' {
                split = Some(p);
                break;
            }
        }
        match split {
            Some(p) => {
                let key = unescape_name(line[..p].trim_end());
                if key.is_empty() {
                    report("a value without a key before '='");
                    continue;
                }
                let value = unquote_value(line[p + 1..].trim_start());
                let k = normalize(&key);
                let s = tree.section_mut(&section);
                s.entries.push((k, value));
            }
            None => report("neither [section] nor key=value"),
        }
    }
    (tree, bad)
}

/// An XML parse failure with its position.
#[derive(Clone, Debug, PartialEq)]
pub struct XmlFault {
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// The parser's message.
    pub message: String,
}

/// Parses FluoRender XML: under the root element, an element with child elements is a section,
/// an element without is a key whose text is the value.
pub fn parse_xml(text: &str) -> Result<Tree, XmlFault> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: 4_000_000,
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        XmlFault {
            line: p.row,
            column: p.col,
            message: e.to_string(),
        }
    })?;
    let mut tree = Tree::new();
    tree.section_mut("");
    // Iterative walk: (element, its section path).
    let mut stack: Vec<(roxmltree::Node, String)> = vec![(doc.root_element(), String::new())];
    while let Some((node, path)) = stack.pop() {
        // Registered when visited (depth first, document order), so rebuilding the XML from
        // the tree lists sibling sections in the order they had.
        tree.section_mut(&path);
        let kids: Vec<roxmltree::Node> = node.children().filter(|c| c.is_element()).collect();
        // Children are pushed in reverse so they are visited in document order.
        let mut sub = Vec::new();
        for k in &kids {
            let name = normalize(k.tag_name().name());
            let has_elems = k.children().any(|c| c.is_element());
            if has_elems {
                if path.split('/').count() >= MAX_DEPTH {
                    let pos = doc.text_pos_at(k.range().start);
                    return Err(XmlFault {
                        line: pos.row,
                        column: pos.col,
                        message: format!("elements nested deeper than {MAX_DEPTH} levels"),
                    });
                }
                let p = if path.is_empty() {
                    name
                } else {
                    format!("{path}/{name}")
                };
                sub.push((*k, p));
            } else {
                let value = k.text().unwrap_or("").to_string();
                tree.section_mut(&path).entries.push((name, value));
            }
        }
        stack.extend(sub.into_iter().rev());
    }
    Ok(tree)
}

/// Parses a `[r;g;b]`, `r g b` or `r,g,b` triple.
pub fn parse_vec3(v: &str) -> Option<[f64; 3]> {
    let t = v.trim();
    let t = t
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .unwrap_or(t);
    let nums: Vec<f64> = t
        .split(|c: char| c == ';' || c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .map(|p| p.parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    match nums.as_slice() {
        [a, b, c] if nums.iter().all(|x| x.is_finite()) => Some([*a, *b, *c]),
        _ => None,
    }
}

/// Parses a number (`-0`, `1e3`, `4.70588`); non-finite values are refused.
pub fn parse_f64(v: &str) -> Option<f64> {
    v.trim().parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Parses an integer (also `3.0`).
pub fn parse_i64(v: &str) -> Option<i64> {
    let t = v.trim();
    t.parse::<i64>().ok().or_else(|| {
        parse_f64(t)
            .filter(|x| x.fract() == 0.0 && x.abs() < 9e15)
            .map(|x| x as i64)
    })
}

/// Parses a boolean: `1`/`0`, `true`/`false` (any case); other integers are true when non-zero.
pub fn parse_bool(v: &str) -> Option<bool> {
    let t = v.trim();
    if t.eq_ignore_ascii_case("true") {
        return Some(true);
    }
    if t.eq_ignore_ascii_case("false") {
        return Some(false);
    }
    parse_i64(t).map(|i| i != 0)
}

/// Formats a number so that parsing it gives the same `f64` back (Rust's shortest round-trip form).
pub fn fmt_f64(x: f64) -> String {
    format!("{x}")
}

/// Formats a triple as FluoRender 2.34 writes colours and vectors: `[r;g;b]`.
pub fn fmt_vec3(v: [f64; 3]) -> String {
    format!("[{};{};{}]", v[0], v[1], v[2])
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn names_normalize() {
        assert_eq!(normalize("mem swap"), "mem_swap");
        assert_eq!(normalize("0"), "_0");
        assert_eq!(normalize_path("/data/volume/0/"), "data/volume/_0");
    }

    #[test]
    fn ini_sections_escapes_and_bad_lines() {
        let (t, bad) = parse_ini("ver_major=2\n[memory\\ settings]\nmem\\ swap=1\nnonsense\n[data/volume/0]\npath=./a b.tif\nsb_text=\"50 \\\"um\\\"\"\n");
        assert_eq!(t.get("", "ver_major"), Some("2"));
        assert_eq!(t.get("memory settings", "mem swap"), Some("1"));
        assert_eq!(t.get("/data/volume/0", "path"), Some("./a b.tif"));
        assert_eq!(t.get("data/volume/0", "sb_text"), Some("50 \"um\""));
        assert_eq!(bad.len(), 1);
        assert_eq!(bad[0].line, 4);
    }

    #[test]
    fn xml_round_trip() {
        let mut t = Tree::new();
        t.set("", "ver_major", "2");
        t.set("settings", "mem swap", "1");
        t.set("data/volume/0", "path", "a&b <c>.tif");
        t.set("data/volume/0/properties", "color", "[1;0;0]");
        t.set("views/0", "empty", "");
        let x = t.to_xml();
        assert!(
            x.contains("<_0>") && x.contains("<mem_swap>1</mem_swap>"),
            "{x}"
        );
        let back = parse_xml(&x).unwrap();
        assert_eq!(back.get("data/volume/0", "path"), Some("a&b <c>.tif"));
        assert_eq!(back.get("settings", "mem swap"), Some("1"));
        assert_eq!(back.get("views/0", "empty"), Some(""));
        assert_eq!(sniff(&x), Some(Container::Xml));
    }

    #[test]
    fn deep_nesting_is_refused() {
        let ini = format!("[{}]\nk=1\n", vec!["a"; 100].join("/"));
        let (_, bad) = parse_ini(&ini);
        assert_eq!(bad.len(), 1);
        let xml = format!(
            "<?xml version=\"1.0\"?><FluoRender>{}<k>1</k>{}</FluoRender>",
            "<a>".repeat(100),
            "</a>".repeat(100)
        );
        assert!(parse_xml(&xml).unwrap_err().message.contains("deeper"));
    }

    #[test]
    fn values() {
        assert_eq!(parse_vec3("[1;0.5;0]"), Some([1.0, 0.5, 0.0]));
        assert_eq!(
            parse_vec3("1.000000 0.682353 0.000000"),
            Some([1.0, 0.682353, 0.0])
        );
        assert_eq!(parse_vec3("1 2"), None);
        assert_eq!(parse_bool("0"), Some(false));
        assert_eq!(parse_bool("true"), Some(true));
        assert_eq!(parse_f64("-0"), Some(0.0));
        assert_eq!(parse_i64("3.0"), Some(3));
        assert_eq!(sniff("{\"a\":1}"), Some(Container::Json));
        assert_eq!(sniff("ver_major=2\n"), Some(Container::Ini));
        assert_eq!(sniff("hello"), None);
    }
}
