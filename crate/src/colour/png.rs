//! A PNG writer for the colour layer (ISO/IEC 15948): 8-bit indexed or RGB, not interlaced,
//! each row filtered as the `png` crate's `Compression::Fast` does (the least sum of
//! |signed bytes| of Up, Sub, Average and Paeth, ties to the later), compressed by `fdeflate`,
//! stored instead where that would be larger. It writes the bytes `png` wrote with those
//! settings, without the rest of that crate (text and ICC chunks, other compressors), which
//! the page's generator module does not need.

/// What the pixels are: indices into a palette of at most 256 sRGB colours, or RGB triples.
#[derive(Debug, Clone, Copy)]
pub enum Pixels<'a> {
    Indexed(&'a [[u8; 3]]),
    Rgb,
}

/// A `w × h` PNG of `data` (one byte a pixel when indexed, three when RGB, rows from the
/// top); empty when PNG cannot hold the size or `data` is not the size.
pub fn encode(w: usize, h: usize, pixels: Pixels<'_>, data: &[u8]) -> Vec<u8> {
    let bpp = match pixels {
        Pixels::Indexed(_) => 1,
        Pixels::Rgb => 3,
    };
    let fits = |n: usize| n > 0 && n <= i32::MAX as usize;
    if !fits(w) || !fits(h) || data.len() != w * h * bpp {
        return Vec::new();
    }
    let zlib = compress(w * bpp, bpp, data).unwrap_or_default();
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&(w as u32).to_be_bytes());
    ihdr.extend_from_slice(&(h as u32).to_be_bytes());
    let colour_type = match pixels {
        Pixels::Indexed(_) => 3,
        Pixels::Rgb => 2,
    };
    ihdr.extend_from_slice(&[8, colour_type, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    if let Pixels::Indexed(palette) = pixels {
        chunk(&mut out, b"PLTE", palette.as_flattened());
    }
    for part in zlib.chunks(i32::MAX as usize) {
        chunk(&mut out, b"IDAT", part);
    }
    chunk(&mut out, b"IEND", &[]);
    out
}

/// The zlib stream of the filtered rows.
fn compress(stride: usize, bpp: usize, data: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut z = fdeflate::Compressor::new(std::io::Cursor::new(Vec::new()))?;
    let mut prev = vec![0; stride];
    let mut row = vec![0; stride + 1];
    for line in data.chunks(stride) {
        row[0] = filter(bpp, &prev, line, &mut row[1..]);
        z.write_data(&row)?;
        prev.copy_from_slice(line);
    }
    let z = z.finish()?.into_inner();
    let rows = (stride + 1) * (data.len() / stride);
    if z.len() <= fdeflate::StoredOnlyCompressor::<()>::compressed_size(rows) {
        return Ok(z);
    }
    let mut stored = fdeflate::StoredOnlyCompressor::new(std::io::Cursor::new(Vec::new()))?;
    for line in data.chunks(stride) {
        stored.write_data(&[0])?;
        stored.write_data(line)?;
    }
    Ok(stored.finish()?.into_inner())
}

/// Filters `line` into `out` by the type of least cost and returns the type (PNG §9.2).
fn filter(bpp: usize, prev: &[u8], line: &[u8], out: &mut [u8]) -> u8 {
    // The sum of |x| over the bytes read as signed, 32 at a time (short sums vectorise).
    let cost = |b: &[u8]| {
        let chunk = |c: &[u8]| c.iter().map(|&x| u32::from((x as i8).unsigned_abs())).sum::<u32>();
        b.chunks(32).map(|c| u64::from(chunk(c))).sum::<u64>()
    };
    let mut best = (u64::MAX, 0);
    // Up, Sub, Average, Paeth: a later type wins a tie; a cost of 0 ends the search.
    for kind in [2, 1, 3, 4] {
        apply(kind, bpp, prev, line, out);
        let c = cost(out);
        if c <= best.0 {
            best = (c, kind);
            if c == 0 {
                return kind;
            }
        }
    }
    if best.1 != 4 {
        apply(best.1, bpp, prev, line, out);
    }
    best.1
}

fn apply(kind: u8, bpp: usize, prev: &[u8], line: &[u8], out: &mut [u8]) {
    let n = line.len();
    let (out, line, prev) = (&mut out[..n], &line[..n], &prev[..n]);
    // The first pixel has no left neighbour (a = c = 0): Sub keeps it, Average halves b,
    // Paeth predicts b. The others: x, a (left), b (above), c (above left).
    let k = bpp.min(n);
    let (head, tail) = out.split_at_mut(k);
    let rest = line[k..].iter().zip(&line[..n - k]).zip(prev[k..].iter().zip(&prev[..n - k]));
    match kind {
        1 => {
            head.copy_from_slice(&line[..k]);
            for (o, ((&x, &a), _)) in tail.iter_mut().zip(rest) {
                *o = x.wrapping_sub(a);
            }
        }
        2 => {
            for ((o, &x), &b) in out.iter_mut().zip(line).zip(prev) {
                *o = x.wrapping_sub(b);
            }
        }
        3 => {
            for ((o, &x), &b) in head.iter_mut().zip(line).zip(prev) {
                *o = x.wrapping_sub(b / 2);
            }
            for (o, ((&x, &a), (&b, _))) in tail.iter_mut().zip(rest) {
                *o = x.wrapping_sub(((a as u16 + b as u16) / 2) as u8);
            }
        }
        _ => {
            for ((o, &x), &b) in head.iter_mut().zip(line).zip(prev) {
                *o = x.wrapping_sub(b);
            }
            for (o, ((&x, &a), (&b, &c))) in tail.iter_mut().zip(rest) {
                *o = x.wrapping_sub(paeth(a, b, c));
            }
        }
    }
}

/// The Paeth predictor (PNG §9.4) without branches: |p − a| = |b − c|, |p − b| = |a − c|,
/// |p − c| = |a + b − 2c|, ties to a, then b.
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (a16, b16, c16) = (a as i16, b as i16, c as i16);
    let (pa, pb, pc) = ((b16 - c16).abs(), (a16 - c16).abs(), (a16 + b16 - 2 * c16).abs());
    let (ab, pab) = if pa <= pb { (a, pa) } else { (b, pb) };
    if pab <= pc {
        ab
    } else {
        c
    }
}

/// Appends one chunk: length, type, data, CRC-32 of type and data.
fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

/// CRC-32 (ISO 3309, PNG Annex D), a byte at a time from a table built once.
fn crc32(bytes: &[u8]) -> u32 {
    use std::sync::OnceLock;
    static TABLE: OnceLock<[u32; 256]> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        std::array::from_fn(|n| {
            (0..8).fold(n as u32, |c, _| if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 })
        })
    });
    !bytes.iter().fold(!0u32, |c, &b| table[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8))
}
