//! The profile JSON file format, with errors located by line and column.
//!
//! serde_json reports where a parse error is; for errors found after parsing (a negative radius, a
//! crossing) a small scanner finds where each element of the top-level `"points"` array starts, so
//! the point index an error names maps back to its place in the file.

use super::{Profile, ProfileError};

/// Parses and validates a profile; see [`Profile::from_json_str`].
pub(super) fn parse(text: &str) -> Result<Profile, ProfileError> {
    let profile: Profile = serde_json::from_str(text).map_err(|e| ProfileError::Json {
        line: e.line(),
        column: e.column(),
        message: e.to_string().split(" at line ").next().unwrap_or_default().to_string(),
    })?;
    profile.validate().map_err(|error| locate(text, error))?;
    Ok(profile)
}

/// Wraps `error` with the line and column of the point it names (or of the file start).
fn locate(text: &str, error: ProfileError) -> ProfileError {
    let starts = point_starts(text);
    let (line, column) = error.point().and_then(|i| starts.get(i).copied()).unwrap_or((1, 1));
    ProfileError::AtLine { line, column, error: Box::new(error) }
}

/// 1-based (line, column) where each element of the top-level `"points"` array begins.
fn point_starts(text: &str) -> Vec<(usize, usize)> {
    let mut starts = Vec::new();
    let (mut line, mut column) = (1usize, 0usize);
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    let mut string = String::new();
    let mut last_key = String::new();
    // Depth of the points array once we are inside it, and whether the next value starts an element.
    let mut points_depth: Option<usize> = None;
    let mut expect_element = false;
    let mut after_colon_key: Option<String> = None;
    for ch in text.chars() {
        if ch == '\n' {
            line += 1;
            column = 0;
        } else {
            column += 1;
        }
        if in_string {
            if escaped {
                escaped = false;
            } else if ch == '\\' {
                escaped = true;
            } else if ch == '"' {
                in_string = false;
                last_key = std::mem::take(&mut string);
            } else {
                string.push(ch);
            }
            continue;
        }
        if ch.is_whitespace() {
            continue;
        }
        if expect_element && ch != ']' {
            starts.push((line, column));
            expect_element = false;
        }
        match ch {
            '"' => {
                in_string = true;
                string.clear();
            }
            ':' => after_colon_key = Some(last_key.clone()),
            '{' | '[' => {
                depth += 1;
                if ch == '[' && depth == 2 && after_colon_key.as_deref() == Some("points") {
                    points_depth = Some(depth);
                    expect_element = true;
                }
                after_colon_key = None;
            }
            '}' | ']' => {
                if points_depth == Some(depth) {
                    points_depth = None;
                    expect_element = false;
                }
                depth = depth.saturating_sub(1);
            }
            ',' => {
                if points_depth == Some(depth) {
                    expect_element = true;
                }
                after_colon_key = None;
            }
            _ => {}
        }
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_starts_follow_the_array_elements() {
        let text = "{\n  \"closed\": false,\n  \"points\": [\n    {\"r\": 0, \"h\": 0},\n    {\"r\": 1, \"h\": 0}, {\"r\": 1, \"h\": 1}\n  ]\n}";
        assert_eq!(point_starts(text), vec![(4, 5), (5, 5), (5, 23)]);
    }

    #[test]
    fn nested_points_key_is_not_the_profile_array() {
        let text = r#"{"meta": {"points": [1, 2]}, "points": [{"r": 0, "h": 0}]}"#;
        assert_eq!(point_starts(text), vec![(1, 41)]);
    }

    #[test]
    fn parse_error_carries_line_and_column() {
        let e = parse("{\n \"points\": [\n  {\"r\": 0, \"h\": }\n ]\n}");
        let Err(ProfileError::Json { line, column, message }) = e else { panic!("{e:?}") };
        assert_eq!(line, 3);
        assert!(column > 1, "{column}");
        assert!(!message.contains("at line"), "{message}");
    }

    #[test]
    fn validation_error_carries_the_line_of_its_point() {
        let text = "{\"points\": [\n {\"r\": 0, \"h\": 0},\n {\"r\": -1, \"h\": 0},\n {\"r\": 0, \"h\": 1}\n]}";
        let e = parse(text);
        let Err(ProfileError::AtLine { line, column, error }) = e else { panic!("{e:?}") };
        assert_eq!((line, column), (3, 2));
        assert!(matches!(*error, ProfileError::NegativeRadius { point: 1, .. }));
    }
}
