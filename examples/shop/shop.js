// Loads <popup-card> for the shop page, from wherever the page is served:
//
// - on a site, from the installed package: `npm install popup-card-0.1.0.tgz` next to this
//   page gives node_modules/popup-card/popup-card.js, and the models sit in models/;
// - from this repository (`bash scripts/serve.sh`, then open /examples/shop/), from the
//   package's source two folders up, ../../web/popup-card.js (built by scripts/build-web.sh),
//   with the models of tests/models.
//
// A site that installs the package can replace this file with one line in the page:
//   <script type="module" src="node_modules/popup-card/popup-card.js"></script>
// (the page's CSP allows no inline script, so an import map would need its hash in the CSP).

const REPO_MODELS = '../../tests/models/';

async function load() {
  try {
    await import('./node_modules/popup-card/popup-card.js');
    return;
  } catch {
    // Not installed here: try the repository's web/ (its request for node_modules was a 404).
  }
  // The models of this page are in the repository's tests/models; set them before the element
  // is defined, so that it loads each model once.
  for (const el of document.querySelectorAll('popup-card[src^="models/"]')) {
    el.setAttribute('src', REPO_MODELS + el.getAttribute('src').slice('models/'.length));
  }
  try {
    await import('../../web/popup-card.js');
  } catch (err) {
    const p = document.createElement('p');
    p.className = 'missing';
    p.setAttribute('role', 'alert');
    p.textContent = 'The <popup-card> element could not be loaded: install the package next to this page '
      + '(npm install popup-card-0.1.0.tgz, from `bash scripts/build-web.sh && npm pack ./web`), or serve '
      + 'the repository root (bash scripts/serve.sh) and open /examples/shop/ after building the page. '
      + `(${/** @type {Error} */ (err).message})`;
    document.querySelector('main')?.prepend(p);
  }
}

load();
