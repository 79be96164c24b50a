//! Every stream format decodes known words (binary in both byte orders, text integers of
//! every width, text floats and their refusals), and the stream rules CI relies on: empty
//! stdin, stdin named only once, a finite stream never rewound.

use crate::common::{bin, pipe_into, run_in, stderr};
use rngharness::GeneratorSpec;
use rngharness::generator::{Generator, Seed};

/// Words with distinct bytes, so a swapped byte order or a wrong width shows.
const WORDS: [u64; 5] = [
    0x0123_4567_89ab_cdef,
    0xfedc_ba98_7654_3210,
    1,
    u64::MAX,
    0x8000_0000_0000_0080,
];

fn open(path: &std::path::Path, format: &str) -> rngharness::Result<Box<dyn Generator>> {
    GeneratorSpec::parse(&format!("file:{},{format}", path.display()))?.build(Seed::Derived(1))
}

/// Every word of the stream, then its error if it ended with one.
fn drain(g: &mut dyn Generator) -> (Vec<u64>, Option<String>) {
    let mut out = Vec::new();
    while let Some(w) = g.next_word() {
        out.push(w);
    }
    (out, g.take_error().map(|e| e.to_string()))
}

#[test]
fn binary_formats_decode_known_words_in_both_byte_orders() {
    let dir = tempfile::tempdir().unwrap();
    for width in [8u32, 16, 32, 64] {
        let n = (width / 8) as usize;
        let mask = if width == 64 {
            u64::MAX
        } else {
            (1 << width) - 1
        };
        let want: Vec<u64> = WORDS.iter().map(|w| w & mask).collect();
        let orders: &[(&str, bool)] = if width == 8 {
            &[("", true)]
        } else {
            &[("le", true), ("be", false)]
        };
        for &(suffix, little) in orders {
            let format = format!("u{width}{suffix}");
            let bytes: Vec<u8> = want
                .iter()
                .flat_map(|w| {
                    let b = w.to_le_bytes();
                    let mut b = b[..n].to_vec();
                    if !little {
                        b.reverse();
                    }
                    b
                })
                .collect();
            let path = dir.path().join(format!("{format}.bin"));
            std::fs::write(&path, &bytes).unwrap();
            let mut g = open(&path, &format).unwrap();
            assert_eq!(g.bits(), width, "{format}");
            assert_eq!(g.range(), (0, mask), "{format}");
            let (got, err) = drain(g.as_mut());
            assert_eq!(got, want, "{format}");
            assert_eq!(err, None, "{format}");
            // A truncated last word is an error naming the file, found when it is opened.
            std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
            if n > 1 {
                let e = open(&path, &format).err().expect("refused").to_string();
                assert!(
                    e.contains(&format!("{format}.bin")) && e.contains("whole number"),
                    "{e}"
                );
            }
        }
    }
    // A byte order is required above 8 bits.
    let e = GeneratorSpec::parse("file:x.bin,u32")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("u32le or u32be"), "{e}");
}

#[test]
fn text_integers_decode_decimal_and_hex_of_every_width() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("words.txt");
    for (width, top) in [
        (8u32, "255"),
        (16, "65535"),
        (32, "4294967295"),
        (64, "18446744073709551615"),
    ] {
        let format = format!("text-u{width}");
        let text = format!("# a comment\n0\n\n{top}\n0x7f\n  17  \n");
        std::fs::write(&path, text).unwrap();
        let mut g = open(&path, &format).unwrap();
        assert_eq!(g.bits(), width);
        let max = if width == 64 {
            u64::MAX
        } else {
            (1 << width) - 1
        };
        let (got, err) = drain(g.as_mut());
        assert_eq!(got, [0, max, 0x7f, 17], "{format}");
        assert_eq!(err, None);
        // One more than the width holds is refused, with its line.
        if width < 64 {
            std::fs::write(&path, format!("1\n{}\n", max as u128 + 1)).unwrap();
            let mut g = open(&path, &format).unwrap();
            let (got, err) = drain(g.as_mut());
            assert_eq!(got, [1]);
            let err = err.expect("an error");
            assert!(
                err.contains("line 2") && err.contains(&format!("does not fit in {width} bits")),
                "{err}"
            );
        }
    }
}

#[test]
fn text_floats_map_to_53_bit_words_and_refuse_what_is_not_in_the_unit_interval() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("u.txt");
    std::fs::write(&path, "0\n0.5\n0.25\n0.9999999999999999\n1e-3\n").unwrap();
    let mut g = open(&path, "text-f64").unwrap();
    assert_eq!(g.bits(), 53);
    let (got, err) = drain(g.as_mut());
    let two53 = (1u64 << 53) as f64;
    assert_eq!(
        got,
        [
            0,
            1 << 52,
            1 << 51,
            (1 << 53) - 1,
            (1e-3 * two53).floor() as u64
        ]
    );
    assert_eq!(err, None);
    // Each refusal ends the stream with the line and the reason; a first line that is
    // refused is found when the stream is opened.
    for (bad, why) in [
        ("1", "not in [0, 1)"),
        ("1.0", "not in [0, 1)"),
        ("-0.5", "not in [0, 1)"),
        ("inf", "not in [0, 1)"),
        ("nan", "not in [0, 1)"),
        ("0.5.1", "not a number"),
        ("abc", "not a number"),
    ] {
        std::fs::write(&path, format!("0.5\n{bad}\n0.5\n")).unwrap();
        let mut g = open(&path, "text-f64").unwrap();
        let (got, err) = drain(g.as_mut());
        assert_eq!(got, [1 << 52], "{bad}");
        let err = err.unwrap_or_default();
        assert!(err.contains("line 2") && err.contains(why), "{bad}: {err}");
        std::fs::write(&path, format!("{bad}\n")).unwrap();
        let e = open(&path, "text-f64").err().expect("refused").to_string();
        assert!(e.contains("line 1") && e.contains(why), "{bad}: {e}");
    }
}

#[test]
fn stdin_empty_and_named_twice_are_refused() {
    let (o, _) = pipe_into(&["run", "stdin:u16be", "--check", "ks-uniform:n=10"], b"");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("stdin: is shorter than one u16be word"),
        "{}",
        stderr(&o)
    );
    let (o, _) = pipe_into(
        &["run", "stdin", "stdin:u8", "--check", "ks-uniform:n=10"],
        &[0u8; 64],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("stdin can be read only once"),
        "{}",
        stderr(&o)
    );
    // Big-endian words through stdin reach the checks as decoded: 2000 words of a 16-bit
    // counter are a whole number of 2-byte words and pass the cycle search (no repeat).
    let bytes: Vec<u8> = (0u16..2000).flat_map(|w| w.to_be_bytes()).collect();
    let (o, j) = pipe_into(
        &["run", "stdin:u16be", "--check", "cycle:budget=2000"],
        &bytes,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(j["generators"][0]["bits"], 16);
    assert_eq!(j["generators"][0]["checks"][0]["samples"], 2000);
}

#[test]
fn a_finite_stream_is_never_rewound() {
    // 3000 words of MT19937: the first check reads 2000 of them and passes; the second
    // needs 2000 more, finds 1000 and is not run (never passed on re-read words); exit 2.
    let dir = tempfile::tempdir().unwrap();
    let words = bin()
        .args(["gen", "mt19937", "--count", "3000", "--format", "bin"])
        .output()
        .unwrap()
        .stdout;
    assert_eq!(words.len(), 12_000);
    let path = dir.path().join("w.bin");
    std::fs::write(&path, &words).unwrap();
    let spec = format!("file:{},u32le", path.display());
    let o = run_in(
        dir.path(),
        &[
            "run",
            &spec,
            "--check",
            "ks-uniform:n=2000",
            "--check",
            "ks-uniform:n=2000,r=1",
            "--json",
            "-",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cs = j["generators"][0]["checks"].as_array().unwrap();
    assert_eq!(cs[0]["verdict"]["kind"], "pass");
    assert_eq!(cs[0]["samples"], 2000);
    assert_eq!(cs[1]["verdict"]["kind"], "not_run");
    let reason = cs[1]["verdict"]["reason"].as_str().unwrap();
    assert!(
        reason.contains("needed 2000 words") && reason.contains("had 1000 left"),
        "{reason}"
    );
    assert_eq!(j["summary"]["pass"], 1);
    assert_eq!(j["summary"]["not_run"], 1);
}

/// Batches (`fill_words`, decoded straight from the reader's buffer) give the same words as
/// one word at a time, for every binary format, also when the bytes arrive in pieces of 7
/// (words split across reads), and one trailing byte is a word of u8 but an error naming the
/// split word for the wider formats.
#[test]
fn batched_decoding_equals_word_by_word_across_split_reads() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    for i in 0..3001u64 {
        bytes.extend_from_slice(&i.wrapping_mul(0x9e37_79b9_7f4a_7c15).to_le_bytes());
    }
    let path = dir.path().join("w.bin");
    std::fs::write(&path, &bytes).unwrap();
    let batched = |spec: &str| -> (Vec<u64>, Option<String>) {
        let mut g = GeneratorSpec::parse(spec)
            .unwrap()
            .build(Seed::Derived(1))
            .unwrap();
        let mut got = Vec::new();
        let mut buf = vec![0u64; 1000];
        loop {
            let n = g.fill_words(&mut buf);
            got.extend_from_slice(&buf[..n]);
            if n < buf.len() {
                break;
            }
        }
        let err = g.take_error().map(|e| e.to_string());
        let _ = g.close();
        (got, err)
    };
    for format in ["u8", "u16le", "u16be", "u32le", "u32be", "u64le", "u64be"] {
        let (want, none) = drain(open(&path, format).unwrap().as_mut());
        assert!(none.is_none());
        let (got, err) = batched(&format!("file:{},{format}", path.display()));
        assert_eq!((&got, &err), (&want, &None), "{format} from the file");
        // The same bytes and one more, from a command that writes 7 bytes at a time.
        let cmd = format!(
            "cmd:python3 -c \"import sys; d=open('{}','rb').read()+bytes([1])\n\
             for k in range(0, len(d), 7): sys.stdout.buffer.write(d[k:k+7]); sys.stdout.buffer.flush()\",{format}",
            path.display()
        );
        let (got, err) = batched(&cmd);
        if format == "u8" {
            assert_eq!(got[..want.len()], want[..]);
            assert_eq!(got[want.len()..], [1]);
            assert_eq!(err, None);
        } else {
            assert_eq!(got, want, "{format} in pieces of 7");
            let e = err.unwrap_or_default();
            assert!(e.contains("middle of a word"), "{format}: {e}");
        }
    }
}
