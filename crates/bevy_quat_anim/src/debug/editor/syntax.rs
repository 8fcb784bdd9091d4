//! A lossless RON syntax tree: every byte of a file (comments, spacing, each number as it
//! was written) kept in the tree, so that printing a tree read from a file gives the file
//! back byte for byte, and an edit rewrites only the values it replaces.

use std::fmt::{self, Write};

/// A value as written.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A number, identifier, string or character literal, exactly as written.
    Atom(String),
    /// A bracketed group: a struct or tuple `( … )` (maybe named: `Euler( … )`), a list
    /// `[ … ]` or a map `{ … }`.
    Group(Group),
}

/// A bracketed group and what is inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// What stands before the bracket: a struct's or variant's name (`Euler`, `Some`), or
    /// nothing.
    pub name: String,
    /// `(`, `[` or `{`.
    pub open: char,
    /// The entries, in order.
    pub entries: Vec<Entry>,
    /// The spacing and comments after the last entry's comma (all of the inside, for an
    /// empty group), before the closing bracket.
    pub tail: String,
}

/// One entry of a group: `key: value` in a struct or map, a bare value in a list or tuple.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The spacing and comments before it.
    pub lead: String,
    /// The key with the spacing round its colon, for a struct's field or a map's entry.
    pub key: Option<Key>,
    /// The value.
    pub value: Node,
    /// The spacing and comments after the value, before its comma (or the closing bracket).
    pub trail: String,
    /// Whether a comma follows.
    pub comma: bool,
}

/// A field name or map key with the spacing round its colon.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    /// As written: `times`, or `"pelvis"` with its quotes.
    pub text: String,
    /// Between the key and the colon.
    pub before_colon: String,
    /// Between the colon and the value.
    pub after_colon: String,
}

/// A whole file: the comments before its value, the value, and what follows it.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxTree {
    /// Spacing and comments before the value.
    pub lead: String,
    /// The file's one value.
    pub value: Node,
    /// Spacing and comments after it.
    pub tail: String,
}

/// Where and why a text is not RON this tree can hold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    /// The byte offset where reading stopped.
    pub offset: usize,
    /// What was expected there.
    pub message: String,
}

impl Key {
    /// A key written as `text: ` (a field's name, or a map's quoted key), as this crate's
    /// files write them.
    #[must_use]
    pub fn new(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            before_colon: String::new(),
            after_colon: " ".into(),
        }
    }

    /// The name the key stands for: a quoted key without its quotes (and escapes).
    #[must_use]
    pub fn name(&self) -> String {
        unquote(&self.text).unwrap_or_else(|| self.text.clone())
    }
}

/// The string a quoted literal `"…"` stands for (`\"`, `\\`, `\n`, `\t` undone); `None`
/// for anything else.
#[must_use]
pub fn unquote(text: &str) -> Option<String> {
    let inner = text.strip_prefix('"')?.strip_suffix('"')?;
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next()? {
                'n' => out.push('\n'),
                't' => out.push('\t'),
                other => out.push(other),
            }
        } else {
            out.push(c);
        }
    }
    Some(out)
}

/// `text` as a quoted RON string literal.
#[must_use]
pub fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            _ => out.push(c),
        }
    }
    out.push('"');
    out
}

impl Node {
    /// The group, for a group.
    #[must_use]
    pub fn group(&self) -> Option<&Group> {
        match self {
            Self::Group(group) => Some(group),
            Self::Atom(_) => None,
        }
    }

    /// The group, for a group, to change.
    pub fn group_mut(&mut self) -> Option<&mut Group> {
        match self {
            Self::Group(group) => Some(group),
            Self::Atom(_) => None,
        }
    }

    /// The text, for an atom.
    #[must_use]
    pub fn atom(&self) -> Option<&str> {
        match self {
            Self::Atom(text) => Some(text),
            Self::Group(_) => None,
        }
    }

    /// The atom read as a number.
    #[must_use]
    pub fn number(&self) -> Option<f32> {
        self.atom()?.parse().ok()
    }

    /// A value read from its text alone (no spacing round it kept).
    ///
    /// # Errors
    /// [`SyntaxError`] where `text` is not one RON value.
    pub fn parse(text: &str) -> Result<Self, SyntaxError> {
        let tree = SyntaxTree::parse(text)?;
        Ok(tree.value)
    }
}

impl Group {
    /// The index of the entry whose key names `name` (`times`, or a map's `"pelvis"`).
    #[must_use]
    pub fn position(&self, name: &str) -> Option<usize> {
        self.entries
            .iter()
            .position(|e| e.key.as_ref().is_some_and(|k| k.name() == name))
    }

    /// The value of the entry keyed `name`.
    #[must_use]
    pub fn field(&self, name: &str) -> Option<&Node> {
        self.position(name).map(|i| &self.entries[i].value)
    }

    /// The value of the entry keyed `name`, to change.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut Node> {
        let i = self.position(name)?;
        Some(&mut self.entries[i].value)
    }

    /// The spacing new entries get: that between two entries where there are two, else the
    /// first entry's, else one space.
    fn spacing(&self) -> String {
        match self.entries.as_slice() {
            [_, second, ..] => second.lead.clone(),
            [first] if first.lead.contains('\n') => first.lead.clone(),
            _ => " ".to_owned(),
        }
    }

    /// Inserts `value` (with `key`) as entry `index` (at most the entry count), spaced as
    /// the entries round it are and with commas kept as the group had them: a group whose
    /// last entry had a comma after it keeps one after its new last.
    pub fn insert(&mut self, index: usize, key: Option<Key>, value: Node) {
        let index = index.min(self.entries.len());
        let spacing = self.spacing();
        let mut entry = Entry {
            lead: spacing.clone(),
            key,
            value,
            trail: String::new(),
            comma: true,
        };
        if index == self.entries.len() {
            if let Some(last) = self.entries.last_mut() {
                entry.comma = last.comma;
                entry.trail = std::mem::take(&mut last.trail);
                last.comma = true;
            } else {
                entry.lead = String::new();
                entry.comma = false;
            }
        } else if index == 0 {
            let first = &mut self.entries[0];
            entry.lead = std::mem::replace(&mut first.lead, spacing);
        }
        self.entries.insert(index, entry);
    }

    /// Removes entry `index` (if there is one), giving its spacing to whatever takes its
    /// place so the group keeps its shape.
    pub fn remove(&mut self, index: usize) -> Option<Entry> {
        if index >= self.entries.len() {
            return None;
        }
        let removed = self.entries.remove(index);
        if index == self.entries.len() {
            if let Some(last) = self.entries.last_mut() {
                last.comma = removed.comma;
                last.trail.clone_from(&removed.trail);
            } else {
                self.tail = format!("{}{}", removed.trail, self.tail);
            }
        } else if index == 0 {
            self.entries[0].lead.clone_from(&removed.lead);
        }
        Some(removed)
    }
}

impl SyntaxTree {
    /// Reads a whole file.
    ///
    /// # Errors
    /// [`SyntaxError`] at the first byte that does not fit: an unclosed bracket or string,
    /// a missing comma, text after the value.
    pub fn parse(text: &str) -> Result<Self, SyntaxError> {
        let mut reader = Reader { text, at: 0 };
        let lead = reader.trivia()?;
        let value = reader.node()?;
        let tail = reader.trivia()?;
        if reader.at < text.len() {
            return Err(reader.error("the end of the file after its value"));
        }
        Ok(Self { lead, value, tail })
    }
}

impl fmt::Display for SyntaxTree {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}{}", self.lead, self.value, self.tail)
    }
}

impl fmt::Display for Node {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Atom(text) => f.write_str(text),
            Self::Group(group) => {
                f.write_str(&group.name)?;
                f.write_char(group.open)?;
                for entry in &group.entries {
                    f.write_str(&entry.lead)?;
                    if let Some(key) = &entry.key {
                        write!(f, "{}{}:{}", key.text, key.before_colon, key.after_colon)?;
                    }
                    write!(f, "{}{}", entry.value, entry.trail)?;
                    if entry.comma {
                        f.write_char(',')?;
                    }
                }
                f.write_str(&group.tail)?;
                f.write_char(closing(group.open))
            }
        }
    }
}

fn closing(open: char) -> char {
    match open {
        '(' => ')',
        '[' => ']',
        _ => '}',
    }
}

/// A cursor over the text.
struct Reader<'a> {
    text: &'a str,
    at: usize,
}

impl Reader<'_> {
    fn error(&self, expected: &str) -> SyntaxError {
        SyntaxError {
            offset: self.at,
            message: format!("expected {expected}"),
        }
    }

    fn rest(&self) -> &str {
        &self.text[self.at..]
    }

    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }

    /// Spacing and comments (`// …` to the line's end, `/* … */` nested), as written.
    fn trivia(&mut self) -> Result<String, SyntaxError> {
        let start = self.at;
        loop {
            let rest = self.rest();
            if let Some(c) = rest.chars().next().filter(|c| c.is_whitespace()) {
                self.at += c.len_utf8();
            } else if rest.starts_with("//") {
                self.at += rest.find('\n').unwrap_or(rest.len());
            } else if rest.starts_with("/*") {
                let mut depth = 0usize;
                let mut i = 0;
                let bytes = rest.as_bytes();
                loop {
                    if i + 1 >= bytes.len() {
                        return Err(self.error("`*/` to close the comment"));
                    }
                    match (bytes[i], bytes[i + 1]) {
                        (b'/', b'*') => {
                            depth += 1;
                            i += 2;
                        }
                        (b'*', b'/') => {
                            depth -= 1;
                            i += 2;
                            if depth == 0 {
                                break;
                            }
                        }
                        _ => i += 1,
                    }
                }
                self.at += i;
            } else {
                return Ok(self.text[start..self.at].to_owned());
            }
        }
    }

    /// A quoted string or character literal, escapes skipped, from its opening quote.
    fn quoted(&mut self, quote: char) -> Result<String, SyntaxError> {
        let start = self.at;
        let mut escaped = false;
        for (i, c) in self.rest().char_indices().skip(1) {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == quote {
                self.at += i + 1;
                return Ok(self.text[start..self.at].to_owned());
            }
        }
        Err(self.error("the closing quote"))
    }

    /// A value: an atom, or a group (an atom directly followed by `(` names the group).
    fn node(&mut self) -> Result<Node, SyntaxError> {
        let name = match self.peek() {
            Some(open @ ('(' | '[' | '{')) => return self.group(String::new(), open),
            Some(q @ ('"' | '\'')) => self.quoted(q)?,
            _ => {
                let start = self.at;
                let len = self
                    .rest()
                    .find(|c: char| c.is_whitespace() || "()[]{},:\"'".contains(c))
                    .unwrap_or(self.rest().len());
                let word = &self.rest()[..len];
                if len == 0 || word.contains("//") || word.contains("/*") {
                    return Err(self.error("a value"));
                }
                self.at += len;
                self.text[start..self.at].to_owned()
            }
        };
        if self.peek() == Some('(') && !name.starts_with(['"', '\'']) {
            return self.group(name, '(');
        }
        Ok(Node::Atom(name))
    }

    fn group(&mut self, name: String, open: char) -> Result<Node, SyntaxError> {
        self.at += open.len_utf8();
        let close = closing(open);
        let mut entries = Vec::new();
        loop {
            let lead = self.trivia()?;
            if self.peek() == Some(close) {
                self.at += 1;
                return Ok(Node::Group(Group {
                    name,
                    open,
                    entries,
                    tail: lead,
                }));
            }
            let first = self.node()?;
            let after = self.trivia()?;
            let (key, value, trail) = if self.peek() == Some(':') {
                let Node::Atom(text) = first else {
                    return Err(self.error("a name or string before `:`"));
                };
                self.at += 1;
                let after_colon = self.trivia()?;
                let value = self.node()?;
                let key = Key {
                    text,
                    before_colon: after,
                    after_colon,
                };
                (Some(key), value, self.trivia()?)
            } else {
                (None, first, after)
            };
            let comma = self.peek() == Some(',');
            if comma {
                self.at += 1;
            } else if self.peek() != Some(close) {
                return Err(self.error(&format!("`,` or `{close}`")));
            }
            entries.push(Entry {
                lead,
                key,
                value,
                trail,
                comma,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(text: &str) {
        let tree = SyntaxTree::parse(text).unwrap();
        assert_eq!(tree.to_string(), text);
    }

    #[test]
    fn every_byte_comes_back() {
        round_trip("(a: 1)");
        round_trip(
            "// head\n(\n    a: [1, 2, 3,],\n    b: Euler(order: ZYX, degrees: (0.0, -1.5, 2)), /* c */\n    m: { \"k\" : (x: \"a,b\") },\n    e: [],\n    s: Some(1),\n)\n// tail\n",
        );
        round_trip("[ /* a /* nested */ one */ 1 , 'c' ]");
    }

    #[test]
    fn inserting_and_removing_keep_the_shape() {
        let mut node = Node::parse("[0.1, 0.2]").unwrap();
        let group = node.group_mut().unwrap();
        group.insert(2, None, Node::Atom("0.3".into()));
        group.insert(0, None, Node::Atom("0.0".into()));
        assert_eq!(node.to_string(), "[0.0, 0.1, 0.2, 0.3]");
        let group = node.group_mut().unwrap();
        group.remove(3);
        group.remove(0);
        assert_eq!(node.to_string(), "[0.1, 0.2]");
        let mut lines = Node::parse("[\n    a,\n    b,\n]").unwrap();
        let group = lines.group_mut().unwrap();
        group.insert(2, None, Node::Atom("c".into()));
        assert_eq!(lines.to_string(), "[\n    a,\n    b,\n    c,\n]");
        let group = lines.group_mut().unwrap();
        group.remove(0);
        assert_eq!(lines.to_string(), "[\n    b,\n    c,\n]");
    }

    #[test]
    fn errors_name_the_offset() {
        let error = SyntaxTree::parse("(a: [1, 2)").unwrap_err();
        assert_eq!(error.offset, 9);
        assert!(error.message.contains("`]`"), "{}", error.message);
        assert!(SyntaxTree::parse("(a: \"open)").is_err());
        assert!(SyntaxTree::parse("(a: 1) 2").is_err());
    }

    #[test]
    fn keys_and_strings() {
        assert_eq!(unquote(&quote("a \"b\" \\ c")).unwrap(), "a \"b\" \\ c");
        let tree = SyntaxTree::parse("{ \"l_foot\": 1 }").unwrap();
        let group = tree.value.group().unwrap();
        assert_eq!(group.field("l_foot").and_then(Node::number), Some(1.0));
    }
}
