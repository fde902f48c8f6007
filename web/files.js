// @ts-check
// Files: the model and project pickers, the Sample button, and dropping files anywhere on the
// page. A project is read (project.js) and its card regenerated, and so re-verified.

import { $ } from './dom.js';
import { SAMPLE, state } from './state.js';
import { NO_EDITS, controlsFromOptions, editsOf } from './settings.js';
import { writeControls } from './controls.js';
import { readProject } from './project.js';
import { aboutFile, showError } from './messages.js';
import { loadModel } from './placement.js';

/**
 * Opens dropped or picked files: a model (a .glb, a .gltf with its .bin files, an .obj with its
 * .mtl files and textures, an .stl, or a .zip of one such as a Sketchfab download), or else a
 * project (.json).
 * @param {Iterable<File>} fileList
 */
export async function openFiles(fileList) {
  const files = [...fileList];
  if (files.length === 0) return;
  const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name)) ?? files.find((f) => /\.(obj|stl|zip)$/i.test(f.name));
  const project = files.find((f) => /\.json$/i.test(f.name));
  if (!main && project) {
    await openProject(project);
    return;
  }
  if (!main) {
    showError(`No model among ${files.map((f) => f.name).join(', ')}: open a .glb, a .gltf with its .bin files, an .obj with its .mtl, an .stl, a .zip of one, or a .popup.json project.`);
    return;
  }
  let inputs;
  try {
    inputs = await Promise.all(files.map(async (f) => ({ name: f.name, bytes: new Uint8Array(await f.arrayBuffer()) })));
  } catch (err) {
    showError(`Could not read ${main.name}: ${/** @type {Error} */ (err).message}`);
    return;
  }
  await loadModel({ name: main.name, files: inputs });
}

/**
 * Opens a project: the model, the settings and the edits, regenerated (and so re-verified).
 * Its placement is the project's: the placement search shows others but applies none.
 * @param {File} file
 * @returns {Promise<boolean>}
 */
export async function openProject(file) {
  let project;
  try {
    project = readProject(await file.text());
  } catch (err) {
    showError(aboutFile(file.name, /** @type {Error} */ (err).message));
    return false;
  }
  const { model, options } = project;
  const controls = controlsFromOptions(options, state.popup?.defaultOptions?.() ?? {});
  writeControls(controls);
  return loadModel(model, { controls, edits: editsOf(options), options, label: file.name }, { auto: false });
}

/** Wires the pickers, the Sample button and dropping files on the page. */
export function attachFiles() {
  for (const id of /** @type {const} */ (['file-input', 'project-input'])) {
    $(id).addEventListener('change', async (e) => {
      const input = /** @type {HTMLInputElement} */ (e.currentTarget);
      const files = [.../** @type {FileList} */ (input.files)];
      input.value = '';
      await openFiles(files);
    });
  }

  $('load-sample').addEventListener('click', () => loadModel(SAMPLE, { edits: NO_EDITS }));

  let dragDepth = 0;
  /** @param {DragEvent} e */
  const hasFiles = (e) => [...(e.dataTransfer?.types ?? [])].includes('Files');
  window.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    dragDepth++;
    document.body.classList.add('dragging');
  });
  window.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    /** @type {DataTransfer} */ (e.dataTransfer).dropEffect = 'copy';
  });
  window.addEventListener('dragleave', () => {
    dragDepth = Math.max(0, dragDepth - 1);
    if (dragDepth === 0) document.body.classList.remove('dragging');
  });
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    dragDepth = 0;
    document.body.classList.remove('dragging');
    if (e.dataTransfer?.files?.length) openFiles(e.dataTransfer.files);
  });
}
