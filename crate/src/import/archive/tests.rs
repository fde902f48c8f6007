use super::*;
use std::io::Write;

/// A zip of these entries (name, bytes), deflated, written by the `zip` crate.
pub(crate) fn zip_of(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let o = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        if name.ends_with('/') {
            z.add_directory(*name, o).unwrap();
        } else {
            z.start_file(*name, o).unwrap();
            z.write_all(bytes).unwrap();
        }
    }
    z.finish().unwrap().into_inner()
}

fn file(name: &str, bytes: Vec<u8>) -> InputFile {
    InputFile { name: name.into(), bytes }
}

#[test]
fn an_archive_opens_into_its_files_named_after_it() {
    let z = zip_of(&[
        ("scene.gltf", b"{}"),
        ("textures/", b""),
        ("textures/a.png", b"png"),
        ("__MACOSX/._scene.gltf", b"fork"),
        ("textures/._a.png", b"fork"),
        ("inner.zip", b"PK"),
    ]);
    let files = [file("house.zip", z), file("other.bin", b"bin".to_vec())];
    let out = expand(&files, &Limits::default()).unwrap();
    let names: Vec<&str> = out.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["house.zip/scene.gltf", "house.zip/textures/a.png", "other.bin"]);
    assert_eq!(out[1].bytes, b"png");
    // No archive: the files as they are, not copied.
    let plain = [file("a.glb", b"glTF".to_vec())];
    assert!(matches!(expand(&plain, &Limits::default()).unwrap(), Cow::Borrowed(_)));
}

#[test]
fn hostile_archives_are_refused_before_they_are_inflated() {
    // A bomb: 20 MB of zeros deflate to some 20 kB.
    let zeros = vec![0u8; 20 << 20];
    let bomb = file("bomb.zip", zip_of(&[("scene.bin", &zeros)]));
    assert!(bomb.bytes.len() < 100_000, "{}", bomb.bytes.len());
    let e = expand(std::slice::from_ref(&bomb), &Limits::default()).unwrap_err();
    assert_eq!(e.kind, crate::error::ErrorKind::Limit);
    assert!(e.message.contains("'bomb.zip/scene.bin'") && e.message.contains("zip bomb"), "{e}");
    // Under the ratio but over the total: random-looking bytes.
    let mut lcg = crate::test_util::Lcg(7);
    let noise: Vec<u8> = (0..3 << 20).map(|_| (lcg.next_u64() >> 56) as u8).collect();
    let big = file("big.zip", zip_of(&[("a.bin", &noise), ("b.bin", &noise)]));
    let limits = Limits { max_input_bytes: 5 << 20, ..Limits::default() };
    let e = expand(std::slice::from_ref(&big), &limits).unwrap_err();
    assert!(e.message.contains("'big.zip' unpacks to more than 5242880 bytes"), "{e}");
    assert!(e.message.contains("'big.zip/b.bin'"), "{e}");
    // 10,000 entries.
    let names: Vec<String> = (0..10_000).map(|i| format!("f{i}.txt")).collect();
    let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b"x"[..])).collect();
    let many = file("many.zip", zip_of(&entries));
    let e = expand(&[many], &Limits::default()).unwrap_err();
    assert_eq!(e.kind, crate::error::ErrorKind::Limit);
    assert!(e.message.contains("'many.zip' holds 10000 entries, above the limit of 1000"), "{e}");
}

#[test]
fn broken_and_empty_archives_say_so() {
    let e = expand(&[file("x.zip", b"PK\x03\x04 not really".to_vec())], &Limits::default())
        .unwrap_err();
    assert!(e.message.starts_with("the archive 'x.zip' cannot be read as a zip archive"), "{e}");
    let e = expand(&[file("e.zip", zip_of(&[("d/", b"")]))], &Limits::default()).unwrap_err();
    assert_eq!(e.message, "the archive 'e.zip' holds no files");
    // An entry whose declared size is smaller than what it inflates to (the size patched in
    // both headers) is refused, not read past its size.
    let mut z = zip_of(&[("a.txt", &[b'a'; 5000])]);
    let mut patched = 0;
    for sig in [&b"PK\x03\x04"[..], &b"PK\x01\x02"[..]] {
        let at = z.windows(4).position(|w| w == sig).unwrap();
        let field = if sig[2] == 3 { at + 22 } else { at + 24 };
        assert_eq!(&z[field..field + 4], &5000u32.to_le_bytes());
        z[field..field + 4].copy_from_slice(&100u32.to_le_bytes());
        patched += 1;
    }
    assert_eq!(patched, 2);
    let e = expand(&[file("forged.zip", z)], &Limits::default()).unwrap_err();
    assert!(e.message.contains("'forged.zip/a.txt'"), "{e}");
}
