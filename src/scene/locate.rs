//! Finding the line of a JSON value by its path, for errors found after parsing (a missing import
//! file, an unknown camera). The text has already parsed, so the scanner may assume valid JSON.

/// One step of a JSON path.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Seg {
    /// An object member.
    Key(String),
    /// An array element.
    Index(usize),
}

/// `a.b[2].c` for a path.
pub(crate) fn display(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The 1-based line where the value at `path` starts, if it exists.
pub(crate) fn line_of(text: &str, path: &[Seg]) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut pos = 0;
    find(bytes, &mut pos, path)?;
    Some(1 + bytes.get(..pos)?.iter().filter(|&&b| b == b'\n').count())
}

fn skip_ws(b: &[u8], pos: &mut usize) {
    while b.get(*pos).is_some_and(|c| c.is_ascii_whitespace()) {
        *pos += 1;
    }
}

/// Moves `pos` to the start of the value at `path` inside the value starting at `pos`.
fn find(b: &[u8], pos: &mut usize, path: &[Seg]) -> Option<()> {
    skip_ws(b, pos);
    let Some((first, rest)) = path.split_first() else {
        return Some(());
    };
    match (b.get(*pos)?, first) {
        (b'{', Seg::Key(want)) => {
            *pos += 1;
            loop {
                skip_ws(b, pos);
                if *b.get(*pos)? == b'}' {
                    return None;
                }
                let key = string(b, pos)?;
                skip_ws(b, pos);
                (*b.get(*pos)? == b':').then_some(())?;
                *pos += 1;
                if key == want.as_bytes() {
                    return find(b, pos, rest);
                }
                skip_value(b, pos)?;
                skip_ws(b, pos);
                if *b.get(*pos)? == b',' {
                    *pos += 1;
                }
            }
        }
        (b'[', Seg::Index(want)) => {
            *pos += 1;
            let mut i = 0;
            loop {
                skip_ws(b, pos);
                if *b.get(*pos)? == b']' {
                    return None;
                }
                if i == *want {
                    return find(b, pos, rest);
                }
                skip_value(b, pos)?;
                skip_ws(b, pos);
                if *b.get(*pos)? == b',' {
                    *pos += 1;
                }
                i += 1;
            }
        }
        _ => None,
    }
}

/// The raw bytes of the string at `pos` (escapes left as written), moving past it.
fn string<'a>(b: &'a [u8], pos: &mut usize) -> Option<&'a [u8]> {
    (*b.get(*pos)? == b'"').then_some(())?;
    let start = *pos + 1;
    let mut i = start;
    loop {
        match *b.get(i)? {
            b'\\' => i += 2,
            b'"' => break,
            _ => i += 1,
        }
    }
    *pos = i + 1;
    b.get(start..i)
}

fn skip_value(b: &[u8], pos: &mut usize) -> Option<()> {
    skip_ws(b, pos);
    match *b.get(*pos)? {
        b'"' => string(b, pos).map(|_| ()),
        b'{' | b'[' => {
            let mut depth = 0usize;
            loop {
                match *b.get(*pos)? {
                    b'"' => {
                        string(b, pos)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth = depth.checked_sub(1)?;
                        if depth == 0 {
                            *pos += 1;
                            return Some(());
                        }
                    }
                    _ => {}
                }
                *pos += 1;
            }
        }
        _ => {
            while b.get(*pos).is_some_and(|c| !matches!(c, b',' | b'}' | b']') && !c.is_ascii_whitespace()) {
                *pos += 1;
            }
            Some(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_of_finds_nested_values() {
        let text = "{\n  \"a\": \"x}\\\"\",\n  \"nodes\": [\n    {\"b\": [1, {\"c\": 2}]},\n    {\n      \"path\": \"m.obj\"\n    }\n  ]\n}";
        let path = [Seg::Key("nodes".into()), Seg::Index(1), Seg::Key("path".into())];
        assert_eq!(line_of(text, &path), Some(6));
        assert_eq!(display(&path), "nodes[1].path");
        let path = [Seg::Key("nodes".into()), Seg::Index(0), Seg::Key("b".into()), Seg::Index(1)];
        assert_eq!(line_of(text, &path), Some(4));
        assert_eq!(line_of(text, &[Seg::Key("zzz".into())]), None);
        assert_eq!(line_of(text, &[Seg::Key("nodes".into()), Seg::Index(7)]), None);
    }
}
