//! A tiny block-style YAML emitter that writes what yaml-cpp's `YAML::Dump` writes for
//! rosbag2's metadata (two-space indent, `- ` list items, `~` for null, `""` for empty).

/// Plain scalar if it is safe, else double quoted (JSON-style escapes are valid YAML).
pub fn quote(s: &str) -> String {
    let plain_ok = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/_-.".contains(c))
        && !s.starts_with('-')
        && !s.starts_with('.')
        && !matches!(
            s.to_ascii_lowercase().as_str(),
            "true" | "false" | "yes" | "no" | "on" | "off" | "null" | "y" | "n"
        )
        && s.parse::<f64>().is_err();
    if plain_ok {
        return s.to_string();
    }
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            '\t' => o.push_str("\\t"),
            '\r' => o.push_str("\\r"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\x{:02x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// Block YAML writer. Keys are written at the current indent; a pending `- ` is consumed by
/// the first key of a list item.
pub struct Yaml {
    out: String,
    indent: usize,
    stack: Vec<usize>,
    item_pending: bool,
}

impl Yaml {
    pub fn new(indent: usize) -> Self {
        Self {
            out: String::new(),
            indent,
            stack: Vec::new(),
            item_pending: false,
        }
    }

    fn key_prefix(&mut self) {
        if self.item_pending {
            self.out.push_str(&" ".repeat(self.indent - 2));
            self.out.push_str("- ");
            self.item_pending = false;
        } else {
            self.out.push_str(&" ".repeat(self.indent));
        }
    }

    /// `key: value` (value already quoted as needed).
    pub fn scalar(&mut self, key: &str, value: &str) {
        self.key_prefix();
        self.out.push_str(key);
        self.out.push_str(": ");
        self.out.push_str(value);
        self.out.push('\n');
    }

    /// `key:` opening a nested map.
    pub fn open(&mut self, key: &str) {
        self.key_prefix();
        self.out.push_str(key);
        self.out.push_str(":\n");
        self.stack.push(self.indent);
        self.indent += 2;
    }

    /// `key:` opening a list whose items are indented by two more.
    pub fn open_list(&mut self, key: &str) {
        self.open(key);
    }

    pub fn close(&mut self) {
        self.indent = self.stack.pop().expect("balanced yaml");
    }

    /// Starts a map list item at the current level.
    pub fn list_item(&mut self) {
        self.stack.push(self.indent);
        self.indent += 2;
        self.item_pending = true;
    }

    pub fn end_item(&mut self) {
        self.close();
    }

    /// `- value` scalar list item.
    pub fn list_scalar(&mut self, value: &str) {
        self.out.push_str(&" ".repeat(self.indent));
        self.out.push_str("- ");
        self.out.push_str(value);
        self.out.push('\n');
    }

    pub fn finish(self) -> String {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting() {
        assert_eq!(quote("/arm1/joint_states"), "/arm1/joint_states");
        assert_eq!(quote(""), "\"\"");
        assert_eq!(quote("true"), "\"true\"");
        assert_eq!(quote("12"), "\"12\"");
        assert_eq!(quote("a: b"), "\"a: b\"");
        assert_eq!(quote("x\"y\n"), "\"x\\\"y\\n\"");
        let v: String = serde_yaml::from_str(&quote("a: \"q\" \\ \u{1}")).unwrap();
        assert_eq!(v, "a: \"q\" \\ \u{1}");
    }
}
