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
 * Decodes the images `modelImages` listed, all at once. Never rejects: an image the browser
 * cannot decode comes back as `{index, error}`, which `generate` turns into a warning naming
 * the image (the card is made without its colour).
 * @param {ModelImage[]} images
 * @returns {Promise<DecodedImage[]>}
 */
export function decodeImages(images) {
  return Promise.all(images.map(decodeImage));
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
