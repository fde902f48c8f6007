// @ts-check
// Texture images decoded by the browser. The generator module (web/pkg) has no PNG or JPEG
// decoder of its own (DESIGN §5): it lists the images a model uses (`modelImages`), the
// browser decodes them here, and `generate` takes the pixels:
//
//   const images = await decodeImages(modelImages(files, options));
//   const card = generate(files, options, onProgress, images);
//
// Runs on the main thread and in workers (createImageBitmap, OffscreenCanvas). The pixels are
// the file's bytes as the glTF specification reads them: no colour-space conversion (an ICC
// profile or gAMA chunk is ignored, as the Rust decoders ignore them) and no EXIF rotation.
// A 2D canvas keeps its pixels with premultiplied alpha, so a translucent texel comes back
// within rounding of its value (opaque texels are exact).

/** @typedef {import('./pkg/popup.js').ModelImage} ModelImage */
/** @typedef {import('./pkg/popup.js').DecodedImage} DecodedImage */

/**
 * The images of the last call, with their bytes: a card made again from the same model (a
 * setting changed) does not decode its textures again (10–40 ms for a 512 × 512 PNG in
 * headless Chromium).
 * @type {{ bytes: Uint8Array, decoded: Promise<DecodedImage> }[]}
 */
let last = [];

/** @param {Uint8Array} a @param {Uint8Array} b */
function same(a, b) {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}

/**
 * Decodes the images `modelImages` listed, all at once (those of the previous call with the
 * same bytes are not decoded again). Never rejects: an image the browser cannot decode comes
 * back as `{index, error}`, which `generate` turns into a warning naming the image (the card
 * is made without its colour).
 * @param {ModelImage[]} images
 * @returns {Promise<DecodedImage[]>}
 */
export function decodeImages(images) {
  const now = images.map((image) => {
    const hit = last.find((l) => same(l.bytes, image.bytes));
    const decoded = hit ? hit.decoded : decodeImage(image);
    return { bytes: image.bytes, decoded: decoded.then((d) => ({ ...d, index: image.index })) };
  });
  last = now;
  return Promise.all(now.map((n) => n.decoded));
}

/** @param {ModelImage} image @returns {Promise<DecodedImage>} */
async function decodeImage({ index, mime, bytes }) {
  const format = mime === 'image/png' ? 'PNG' : 'JPEG';
  try {
    const blob = new Blob([/** @type {Uint8Array<ArrayBuffer>} */ (bytes)], { type: mime });
    const bitmap = await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none', imageOrientation: 'none' });
    try {
      const { width, height } = bitmap;
      const canvas = new OffscreenCanvas(width, height);
      const ctx = canvas.getContext('2d', { willReadFrequently: true });
      if (!ctx) throw new Error('the browser gave no 2D canvas to read its pixels');
      ctx.drawImage(bitmap, 0, 0);
      return { index, width, height, rgba: ctx.getImageData(0, 0, width, height).data };
    } finally {
      bitmap.close();
    }
  } catch (err) {
    const why = err instanceof Error ? err.message : String(err);
    return { index, error: `its ${format} data is broken (the browser could not decode it: ${why})` };
  }
}
