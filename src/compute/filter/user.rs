//! The user-kernel contract: FluoRender's `kernel_main` source, rewritten for the channel's
//! sample type without moving a line, and compiler logs pointed back at the user's file.

use crate::volume::SampleType;

/// The defines a kernel gets for a channel: `DWL` (result element type), `VSCL` (what a
/// normalized `[0, 1]` value is multiplied by before it is stored) and `MAX_INT` (the
/// channel's `max_value`, as a float literal).
#[derive(Clone, Debug, PartialEq)]
pub struct KernelDefines {
    /// `DWL`: `unsigned char`, `unsigned short` or `float`.
    pub dwl: &'static str,
    /// `VSCL`: `255`, `65535` or `<max_value>f`.
    pub vscl: String,
    /// `MAX_INT`: `<max_value>f`.
    pub max_int: String,
    /// Whether lines are rewritten at all (8-bit sources keep their own defines, as in
    /// FluoRender).
    pub rewrite: bool,
}

/// A float literal that OpenCL C parses back to the same f32.
pub fn float_literal(v: f32) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        format!("{s}f")
    } else {
        format!("{s}.0f")
    }
}

impl KernelDefines {
    /// The defines for a channel of `sample` with `max_value` (float channels pass
    /// `VSCL = max_value`; see [`super`] for the float rule).
    pub fn for_channel(sample: SampleType, max_value: f32) -> Self {
        match sample {
            SampleType::U8 => KernelDefines {
                dwl: "unsigned char",
                vscl: "255".into(),
                max_int: float_literal(255.0),
                rewrite: false,
            },
            SampleType::U16 => KernelDefines {
                dwl: "unsigned short",
                vscl: "65535".into(),
                max_int: float_literal(max_value),
                rewrite: true,
            },
            SampleType::F32 => KernelDefines {
                dwl: "float",
                vscl: float_literal(max_value),
                max_int: float_literal(max_value),
                rewrite: true,
            },
        }
    }
}

/// FluoRender's bit-depth patching (`KernelFactory::program`): every line starting
/// `#define DWL `, `#define VSCL ` or `#define MAX_INT ` gets the channel's value, and the
/// rest of the old line is commented out on the same line, so line numbers do not move.
pub fn rewrite_source(src: &str, defines: &KernelDefines) -> String {
    if !defines.rewrite {
        return src.to_string();
    }
    let patch = |line: &str| -> Option<String> {
        let t = line.trim_start();
        let indent = &line[..line.len() - t.len()];
        for (key, value) in [
            ("#define DWL ", defines.dwl.to_string()),
            ("#define VSCL ", defines.vscl.clone()),
            ("#define MAX_INT ", defines.max_int.clone()),
        ] {
            if let Some(rest) = t.strip_prefix(key) {
                let rest = rest.trim_end_matches('\r');
                return Some(format!("{indent}{key}{value} // was: {rest}"));
            }
        }
        None
    };
    // Split on '\n' only, so the line count (and any '\r') is exactly preserved.
    src.split('\n')
        .map(|l| patch(l).unwrap_or_else(|| l.to_string()))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Whether the source defines `DWL` on a line the rewriting sees (a 16-bit or float channel
/// with a kernel that hard-codes `unsigned char` would write the wrong element type).
pub fn has_dwl_define(src: &str) -> bool {
    src.lines()
        .any(|l| l.trim_start().starts_with("#define DWL "))
}

/// Points a compiler log at `file`: `<anything>:LINE:COL:` locations name the user's file
/// (line numbers are already the file's, since rewriting keeps lines in place); ocl's banner
/// lines are dropped.
pub fn map_build_log(log: &str, file: &str) -> String {
    let mut out = Vec::new();
    for line in log.lines() {
        let t = line.trim();
        if t.starts_with("####") || t.is_empty() {
            continue;
        }
        out.push(match location_token(line) {
            Some((start, end)) => format!("{}{}{}", &line[..start], file, &line[end..]),
            None => line.to_string(),
        });
    }
    out.join("\n")
}

/// One compiler message of a build log, at a line of the user's file.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BuildMessage {
    /// Line (1-based) in the user's file.
    pub line: u32,
    /// Column (1-based).
    pub column: u32,
    /// What the compiler says (`error: …`, `warning: …`).
    pub text: String,
}

impl BuildMessage {
    /// Whether it is an error (not a warning or note).
    pub fn is_error(&self) -> bool {
        self.text.contains("error")
    }
}

/// The located messages of a build log as [`map_build_log`] leaves it for `file`: every
/// `FILE:LINE:COL: message` line, in order; the compiler's echo of the source and its caret
/// lines are left out.
pub fn build_messages(log: &str, file: &str) -> Vec<BuildMessage> {
    let mut out = Vec::new();
    let named = format!("{file}:");
    for line in log.lines() {
        // The file's own name first (it may hold spaces), else any `NAME:LINE:COL:`.
        let located = line
            .find(&named)
            .map(|p| (p, p + file.len()))
            .or_else(|| location_token(line));
        let Some((start, end)) = located else {
            continue;
        };
        // Some compilers put the severity first (`error: FILE:LINE:COL: message`).
        let prefix = line[..start].trim();
        let mut parts = line[end + 1..].splitn(3, ':');
        let (Some(l), Some(c), Some(rest)) = (parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        let (Ok(l), Ok(c)) = (l.parse::<u32>(), c.parse::<u32>()) else {
            continue;
        };
        out.push(BuildMessage {
            line: l,
            column: c,
            text: if prefix.is_empty() {
                rest.trim().to_string()
            } else {
                format!("{prefix} {}", rest.trim())
            },
        });
    }
    out
}

/// Byte range of the source-name token before the first `:LINE:COL:` in `line`.
fn location_token(line: &str) -> Option<(usize, usize)> {
    let b = line.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b':' {
            let digits = |mut j: usize| -> Option<usize> {
                let s = j;
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
                (j > s && j < b.len() && b[j] == b':').then_some(j)
            };
            if let Some(j) = digits(i + 1) {
                if digits(j + 1).is_some() {
                    let start = line[..i]
                        .rfind(char::is_whitespace)
                        .map(|p| p + 1)
                        .unwrap_or(0);
                    if start < i {
                        return Some((start, i));
                    }
                }
            }
        }
        i += 1;
    }
    None
}

/// The signature FluoRender calls, for messages.
pub const SIGNATURE: &str = "__kernel void kernel_main(read_only image3d_t data, __global DWL* result, unsigned int x, unsigned int y, unsigned int z)";

/// What is wrong with a `kernel_main`'s parameters, from the argument count and (when the
/// device reports it) each argument's type name; `None` when nothing can be pinned down.
pub fn signature_problem(type_names: &[Option<String>], dwl: &str) -> Option<String> {
    if type_names.len() != 5 {
        return Some(format!(
            "it takes {} argument(s), FluoRender passes 5",
            type_names.len()
        ));
    }
    let want_ptr = match dwl {
        "unsigned char" => "uchar*",
        "unsigned short" => "ushort*",
        _ => "float*",
    };
    let expected = ["image3d_t", want_ptr, "uint", "uint", "uint"];
    for (i, (got, want)) in type_names.iter().zip(expected).enumerate() {
        let Some(got) = got else { continue };
        let g = got.replace(' ', "");
        let ok = match i {
            0 => g.contains("image3d_t"),
            1 => g == want || g == format!("{dwl}*").replace(' ', ""),
            _ => g == "uint" || g == "unsignedint",
        };
        if !ok {
            return Some(format!(
                "argument {i} is `{got}`, FluoRender passes `{}`",
                match i {
                    0 => "read_only image3d_t".to_string(),
                    1 => format!("__global {dwl}* (DWL for this channel)"),
                    _ => "unsigned int".to_string(),
                }
            ));
        }
    }
    None
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn build_messages_are_located() {
        let log = "#### ocl banner\n<stdin>:4:9: error: use of undeclared identifier 'q'\n  result[i] = q;\n        ^\n<stdin>:7:1: warning: no newline\n1 error generated.";
        let m = build_messages(&map_build_log(log, "my kernel.cl"), "my kernel.cl");
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].line, m[0].column), (4, 9));
        assert_eq!(m[0].text, "error: use of undeclared identifier 'q'");
        assert!(m[0].is_error() && !m[1].is_error());
        assert_eq!(m[1].line, 7);
        let pocl = "error: bad.cl:21:12: use of undeclared identifier 'q'";
        let m = build_messages(pocl, "bad.cl");
        assert_eq!((m[0].line, m[0].column), (21, 12));
        assert_eq!(m[0].text, "error: use of undeclared identifier 'q'");
        assert!(m[0].is_error());
    }

    #[test]
    fn rewriting_keeps_lines_and_patches_defines() {
        let src = "#define DWL unsigned char\r\n  #define VSCL 255\n#define MAX_INT 255\n#define DWLX 1\nx";
        let d = KernelDefines::for_channel(SampleType::U16, 4095.0);
        let out = rewrite_source(src, &d);
        assert_eq!(out.split('\n').count(), src.split('\n').count());
        let lines: Vec<&str> = out.split('\n').collect();
        assert_eq!(lines[0], "#define DWL unsigned short // was: unsigned char");
        assert_eq!(lines[1], "  #define VSCL 65535 // was: 255");
        assert_eq!(lines[2], "#define MAX_INT 4095.0f // was: 255");
        assert_eq!(lines[3], "#define DWLX 1");
        let d8 = KernelDefines::for_channel(SampleType::U8, 255.0);
        assert_eq!(rewrite_source(src, &d8), src);
        let df = KernelDefines::for_channel(SampleType::F32, 2.5);
        assert!(rewrite_source(src, &df).starts_with("#define DWL float //"));
        assert!(rewrite_source(src, &df).contains("#define VSCL 2.5f //"));
    }

    #[test]
    fn logs_name_the_users_file() {
        let log = "###### BUILD LOG ######\n<source>:12:5: error: use of undeclared identifier 'nope'\n    nope;\n    ^\n/tmp/pocl/abc.cl:3:1: warning: x";
        let m = map_build_log(log, "my.cl");
        assert!(m.contains("my.cl:12:5: error"), "{m}");
        assert!(m.contains("my.cl:3:1: warning"), "{m}");
        assert!(!m.contains("####"));
    }

    #[test]
    fn signatures() {
        let ok = ["image3d_t", "uchar*", "uint", "uint", "uint"].map(|s| Some(s.to_string()));
        assert_eq!(signature_problem(&ok, "unsigned char"), None);
        assert!(signature_problem(&ok, "unsigned short")
            .unwrap()
            .contains("argument 1"));
        assert!(signature_problem(&ok[..3], "unsigned char")
            .unwrap()
            .contains("3 argument"));
    }
}
