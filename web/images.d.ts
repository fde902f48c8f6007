// Types of images.js: the browser's decoders for the generator's texture images.
import type { DecodedImage, ModelImage } from './pkg/popup.js';

/**
 * Decodes the images `modelImages(files, options)` lists, for `generate(files, options,
 * onProgress, images)`: the generator module has no PNG or JPEG decoder of its own. Never
 * rejects: an image the browser cannot decode comes back as `{index, error}`, which `generate`
 * turns into a warning naming it.
 */
export declare function decodeImages(images: ModelImage[]): Promise<DecodedImage[]>;
