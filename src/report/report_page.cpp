#include "report/report_page.h"

namespace ml {

const char* report_page_style() {
  return R"CSS(
body { font: 14px/1.4 sans-serif; margin: 16px; background: #f4f4f4; color: #222; }
h1 { font-size: 20px; margin: 0 0 4px; } h2 { font-size: 16px; margin: 20px 0 6px; }
.view { position: relative; overflow: hidden; background: #333 repeating-conic-gradient(#3a3a3a 0 25%, #303030 0 50%) 0 0 / 16px 16px;
        cursor: grab; user-select: none; }
.view.big { width: 100%; max-width: 960px; height: 540px; }
.view.small { width: 240px; height: 180px; }
.view .layer { position: absolute; inset: 0; }
.view img { position: absolute; left: 0; top: 0; transform-origin: 0 0; image-rendering: pixelated; max-width: none; }
.view .line { position: absolute; top: 0; bottom: 0; width: 2px; background: #ff0; pointer-events: none; }
.view .tag { position: absolute; top: 4px; padding: 1px 6px; background: rgba(0,0,0,.6); color: #fff; font-size: 12px; pointer-events: none; }
.grid { display: flex; flex-wrap: wrap; gap: 10px; }
figure { margin: 0; } figcaption { font-size: 12px; max-width: 240px; }
.controls { margin: 6px 0; display: flex; flex-wrap: wrap; gap: 12px; align-items: center; }
table { border-collapse: collapse; background: #fff; font-size: 12px; }
td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: right; white-space: nowrap; }
td:first-child, th:first-child, td.text { text-align: left; }
.scroll { overflow-x: auto; }
canvas.crop { image-rendering: pixelated; border: 1px solid #999; cursor: zoom-in; }
.crops td { vertical-align: top; text-align: center; }
.legend { font-size: 12px; }
#selfcheck { font-size: 11px; color: #666; white-space: pre-wrap; }
)CSS";
}

const char* report_page_script() {
  return R"JS(
'use strict';
const data = JSON.parse(document.getElementById('report-data').textContent);
const W = data.width, H = data.height;
const byId = {};
for (const im of data.images) byId[im.id] = im;
// One zoom/pan state for every view: zoom (1 = fit) and the image point at the view's centre.
const state = { zoom: 1, cx: W / 2, cy: H / 2 };
const views = [];
function place(view) {
  const vw = view.el.clientWidth, vh = view.el.clientHeight;
  const s = Math.min(vw / W, vh / H) * state.zoom;
  const tx = vw / 2 - state.cx * s, ty = vh / 2 - state.cy * s;
  for (const img of view.el.querySelectorAll('img'))
    img.style.transform = `translate(${tx}px, ${ty}px) scale(${s})`;
  return { s, tx, ty };
}
function placeAll() { for (const v of views) place(v); }
function makeView(el) {
  const view = { el };
  views.push(view);
  let drag = null;
  el.addEventListener('wheel', (e) => {
    e.preventDefault();
    const r = el.getBoundingClientRect(), px = e.clientX - r.left, py = e.clientY - r.top;
    const { s, tx, ty } = place(view);
    const u = (px - tx) / s, v = (py - ty) / s;
    state.zoom = Math.min(64, Math.max(0.25, state.zoom * (e.deltaY < 0 ? 1.25 : 0.8)));
    const s2 = Math.min(el.clientWidth / W, el.clientHeight / H) * state.zoom;
    state.cx = (el.clientWidth / 2 - (px - u * s2)) / s2;
    state.cy = (el.clientHeight / 2 - (py - v * s2)) / s2;
    placeAll();
  }, { passive: false });
  el.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY }; el.style.cursor = 'grabbing'; });
  window.addEventListener('mouseup', () => { drag = null; el.style.cursor = ''; });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    const { s } = place(view);
    state.cx -= (e.clientX - drag.x) / s;
    state.cy -= (e.clientY - drag.y) / s;
    drag = { x: e.clientX, y: e.clientY };
    placeAll();
  });
  el.addEventListener('dblclick', () => { state.zoom = 1; state.cx = W / 2; state.cy = H / 2; placeAll(); });
  return view;
}
function imageElement(id, which) {
  const img = new Image();
  img.src = which === 'error' ? byId[id].error : byId[id].png;
  img.width = W; img.height = H;
  img.dataset.id = id; img.dataset.which = which;
  return img;
}
// The grid of every image (and below it every error map), all in step.
function buildGrid(container, which) {
  for (const im of data.images) {
    if (which === 'error' && !im.error) continue;
    const fig = document.createElement('figure');
    const el = document.createElement('div');
    el.className = 'view small';
    el.appendChild(imageElement(im.id, which));
    fig.appendChild(el);
    const cap = document.createElement('figcaption');
    cap.textContent = im.label + (im.relmse !== undefined ? `  relMSE ${im.relmse}` : '');
    fig.appendChild(cap);
    container.appendChild(fig);
    makeView(el);
  }
}
buildGrid(document.getElementById('grid-images'), 'image');
buildGrid(document.getElementById('grid-errors'), 'error');

// Flip or swipe between any two images (A over B).
const cmp = document.getElementById('compare-view');
const layerB = document.createElement('div'), layerA = document.createElement('div');
layerB.className = layerA.className = 'layer';
const line = document.createElement('div'); line.className = 'line';
const tagA = document.createElement('div'), tagB = document.createElement('div');
tagA.className = tagB.className = 'tag'; tagA.style.left = '4px'; tagB.style.right = '4px';
cmp.append(layerB, layerA, line, tagA, tagB);
const cmpView = makeView(cmp);
const selA = document.getElementById('sel-a'), selB = document.getElementById('sel-b');
for (const im of data.images) for (const which of ['image', 'error']) {
  if (which === 'error' && !im.error) continue;
  for (const sel of [selA, selB]) {
    const o = document.createElement('option');
    o.value = im.id + ':' + which;
    o.textContent = im.label + (which === 'error' ? ' (relMSE map)' : '');
    sel.appendChild(o);
  }
}
selA.selectedIndex = data.images.length > 1 ? 1 : 0;  // the first run over the reference
selB.selectedIndex = 0;
let swipeX = 0.5, flipped = false;
function mode() { return document.querySelector('input[name=mode]:checked').value; }
function showCompare() {
  const [ida, wa] = selA.value.split(':'), [idb, wb] = selB.value.split(':');
  layerA.replaceChildren(imageElement(ida, wa));
  layerB.replaceChildren(imageElement(idb, wb));
  tagA.textContent = 'A: ' + selA.options[selA.selectedIndex].textContent;
  tagB.textContent = 'B: ' + selB.options[selB.selectedIndex].textContent;
  updateCompare();
  place(cmpView);
}
function updateCompare() {
  const w = cmp.clientWidth;
  if (mode() === 'swipe') {
    layerA.style.visibility = 'visible';
    layerA.style.clipPath = `inset(0 ${(1 - swipeX) * w}px 0 0)`;
    line.style.display = 'block';
    line.style.left = `${swipeX * w - 1}px`;
  } else {
    layerA.style.clipPath = 'none';
    layerA.style.visibility = flipped ? 'hidden' : 'visible';
    line.style.display = 'none';
  }
}
cmp.addEventListener('mousemove', (e) => {
  if (mode() !== 'swipe' || e.buttons) return;
  const r = cmp.getBoundingClientRect();
  swipeX = Math.min(1, Math.max(0, (e.clientX - r.left) / r.width));
  updateCompare();
});
function flip() { flipped = !flipped; updateCompare(); }
document.getElementById('flip').addEventListener('click', flip);
window.addEventListener('keydown', (e) => { if (e.key === 'f' || e.key === 'F') flip(); });
let timer = null;
document.getElementById('autoflip').addEventListener('change', (e) => {
  if (timer) clearInterval(timer);
  timer = e.target.checked ? setInterval(flip, 700) : null;
});
for (const r of document.querySelectorAll('input[name=mode]')) r.addEventListener('change', updateCompare);
selA.addEventListener('change', showCompare);
selB.addEventListener('change', showCompare);
showCompare();
window.addEventListener('resize', placeAll);

// Crops: every image's pixels in each chosen rectangle, nearest-neighbour enlarged; a click
// zooms every view onto the rectangle.
const sources = {};
for (const im of data.images) { const img = new Image(); img.src = im.png; sources[im.id] = img; }
function drawCrops() {
  for (const c of document.querySelectorAll('canvas.crop')) {
    const r = data.crops[+c.dataset.crop];
    const ctx = c.getContext('2d');
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(sources[c.dataset.id], r.x, r.y, r.width, r.height, 0, 0, c.width, c.height);
    c.onclick = () => {
      state.cx = r.x + r.width / 2; state.cy = r.y + r.height / 2;
      state.zoom = Math.max(1, Math.min(64, Math.min(W / r.width, H / r.height) * 0.9));
      placeAll();
      cmp.scrollIntoView({ behavior: 'smooth' });
    };
  }
}

// Self-check for the browser test: every image decoded at the film size, every crop drawn
// with non-uniform pixels, the table's cells as read back from the DOM, a zoom on one view
// followed by all, the reset, and flip.
async function selfCheck() {
  const all = [...document.images, ...Object.values(sources)];
  const failed = [];
  await Promise.all(all.map((img) => img.decode().catch(() => failed.push(img.dataset.id || 'source'))));
  drawCrops();
  let decoded = 0;
  for (const img of all) if (img.complete && img.naturalWidth === W && img.naturalHeight === H) decoded++;
  let cropsDrawn = 0;
  const canvases = document.querySelectorAll('canvas.crop');
  for (const c of canvases) {
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let lo = 255, hi = 0;
    for (let i = 0; i < px.length; i += 4) { const v = px[i] + px[i + 1] + px[i + 2]; lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (hi > lo) cropsDrawn++;
  }
  const table = [...document.querySelectorAll('#stats-table tr')].map((tr) => [...tr.children].map((td) => td.textContent));
  // Zoom on one view: every view must show the same image point at its centre, at the same zoom.
  const first = views[0].el, r = first.getBoundingClientRect();
  first.dispatchEvent(new WheelEvent('wheel', { deltaY: -100, clientX: r.left + r.width / 4, clientY: r.top + r.height / 4, cancelable: true }));
  const centres = views.map((v) => {
    const m = new DOMMatrix(getComputedStyle(v.el.querySelector('img')).transform);
    return [(v.el.clientWidth / 2 - m.e) / m.a, (v.el.clientHeight / 2 - m.f) / m.a];
  });
  const zoomSynced = state.zoom === 1.25 && state.cx !== W / 2 &&
    centres.every((c) => Math.abs(c[0] - state.cx) < 1e-3 && Math.abs(c[1] - state.cy) < 1e-3);
  first.dispatchEvent(new MouseEvent('dblclick'));
  const resetWorks = state.zoom === 1 && state.cx === W / 2 && state.cy === H / 2;
  // Flip shows B, then A again.
  document.querySelector('input[name=mode][value=flip]').checked = true;
  updateCompare();
  flip();
  const showsB = layerA.style.visibility === 'hidden';
  flip();
  const flipWorks = showsB && layerA.style.visibility === 'visible';
  document.querySelector('input[name=mode][value=swipe]').checked = true;
  updateCompare();
  const result = {
    images: all.length, decoded, failed, expected_images: data.images.length,
    crops: canvases.length, crops_drawn: cropsDrawn, table,
    plot_points: document.querySelectorAll('#plot circle').length,
    views: views.length, zoom_synced: zoomSynced, reset_works: resetWorks, flip_works: flipWorks,
  };
  const el = document.getElementById('selfcheck');
  el.textContent = JSON.stringify(result);
  el.dataset.status = failed.length === 0 && decoded === all.length && cropsDrawn === canvases.length &&
    zoomSynced && resetWorks && flipWorks ? 'ok' : 'fail';
}
selfCheck();
)JS";
}

}  // namespace ml
