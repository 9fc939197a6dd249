// The annotation page of `varen annotate`: one scan at a time as a point cloud (with its
// registration when the server has one), the model's landmark list, picking and saving. Every
// request carries the page's token; every server error ({"error": ...}) is shown in #error.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const element = (id) => document.getElementById(id);

// State the browser test reads: the viewer, the session, and per item the landmarks placed
// (name -> [x, y, z] in the scan's units).
const annotate = {
  viewer: null,
  names: [],
  items: [],
  placed: [],
  current: -1,
  selected: null,
  points: null,
  loadedMs: null,
  unsaved: new Set(),  // Items whose landmarks changed since they were last saved.
};
window.annotate = annotate;

function url(path, parameters) {
  return path + '?' + new URLSearchParams(Object.assign({}, parameters, {token: token})).toString();
}

// The response of a request, or throws an Error with the server's message.
async function request(path, parameters, init) {
  const response = await fetch(url(path, parameters), init);
  if (response.ok) return response;
  let message = response.status + ' ' + response.statusText;
  try {
    message = (await response.json()).error || message;
  } catch (ignored) {
    // The body was not JSON: the status line is all there is to show.
  }
  throw new Error(message);
}

function showError(message) {
  element('error').textContent = message;
  if (message) element('message').textContent = '';
}

function showMessage(message) {
  element('message').textContent = message;
  element('error').textContent = '';
}

function format(point) {
  return point.map((c) => c.toFixed(1)).join(', ');
}

function updateLandmarks() {
  const item = annotate.items[annotate.current], placed = annotate.placed[annotate.current];
  const table = element('landmarks');
  table.textContent = '';
  for (const name of annotate.names) {
    const row = table.insertRow();
    row.className = 'landmark' + (name === annotate.selected ? ' selected' : '');
    row.dataset.name = name;
    row.insertCell().textContent = name;
    const where = row.insertCell();
    where.className = 'where' + (placed[name] ? '' : ' missing');
    where.textContent = placed[name] ? format(placed[name]) + ' ' + item.units : 'missing';
    const remove = document.createElement('button');
    remove.textContent = 'delete';
    remove.disabled = !placed[name];
    remove.onclick = (event) => {
      event.stopPropagation();
      delete placed[name];
      annotate.unsaved.add(annotate.current);
      updateLandmarks();
    };
    row.insertCell().appendChild(remove);
    row.onclick = () => {
      annotate.selected = name;
      updateLandmarks();
    };
  }
  const missing = annotate.names.filter((name) => !placed[name]);
  element('missing').textContent = missing.length === 0 ? 'All ' + annotate.names.length + ' landmarks placed.' :
                                                          'Missing (' + missing.length + '): ' + missing.join(', ');
  annotate.viewer.setMarkers(Object.keys(placed).map((name) => ({
    position: placed[name],
    color: name === annotate.selected ? [1.0, 0.75, 0.0] : [0.85, 0.1, 0.1],
  })));
}

// Item `index`'s points and mesh as typed arrays: {points, mesh: {vertices, faces} or null}.
async function fetchItem(index) {
  const item = annotate.items[index];
  const points = new Float32Array(await (await request('/api/scan', {scan: item.scan})).arrayBuffer());
  if (!item.mesh) return {points: points, mesh: null};
  const bytes = await (await request('/api/mesh', {scan: item.scan})).arrayBuffer();
  const counts = new Uint32Array(bytes, 0, 2);
  return {
    points: points,
    mesh: {vertices: new Float32Array(bytes, 8, 3 * counts[0]), faces: new Uint32Array(bytes, 8 + 12 * counts[0], 3 * counts[1])},
  };
}

// Shows item `index`; `data` is its fetchItem() when already requested.
async function openItem(index, data) {
  annotate.current = index;
  const item = annotate.items[index];
  element('scan').value = String(index);
  element('item-note').textContent = (item.frame ? 'frame ' + item.frame + '. ' : '') + (item.note || '');
  element('status').textContent = 'loading ' + item.scan + ' ...';
  const {points, mesh} = await (data || fetchItem(index));
  annotate.points = points;
  annotate.viewer.mesh = null;
  annotate.viewer.setPoints(points);
  element('show-mesh').disabled = !mesh;
  if (mesh) {
    annotate.viewer.setMesh(mesh.vertices, mesh.faces, null);
    annotate.viewer.setVisible('mesh', element('show-mesh').checked);
  }
  if (!annotate.selected || annotate.placed[index][annotate.selected]) annotate.selected = nextMissing();
  updateLandmarks();
  element('status').textContent = points.length / 3 + ' points, ' + item.units + ': ' + item.scan + ' -> ' +
      item.landmarks_path;
  if (annotate.loadedMs === null) annotate.loadedMs = performance.now();
}

function nextMissing() {
  const placed = annotate.placed[annotate.current];
  return annotate.names.find((name) => !placed[name]) || annotate.names[0];
}

function place(x, y) {
  if (annotate.current < 0 || !annotate.selected) return;
  const index = annotate.viewer.pick(x, y);
  if (index < 0) {
    showError('no scan point under the cursor');
    return;
  }
  const p = annotate.points;
  annotate.placed[annotate.current][annotate.selected] = [p[3 * index], p[3 * index + 1], p[3 * index + 2]];
  annotate.unsaved.add(annotate.current);
  showError('');
  annotate.selected = nextMissing();
  updateLandmarks();
}

async function save() {
  const item = annotate.items[annotate.current];
  const body = JSON.stringify({units: item.units, landmarks: annotate.placed[annotate.current]});
  try {
    const response = await request('/api/landmarks', {scan: item.scan}, {method: 'POST', body: body});
    const written = (await response.json()).written;
    annotate.unsaved.delete(annotate.current);
    showMessage('Saved ' + Object.keys(annotate.placed[annotate.current]).length + ' landmarks to ' + written);
  } catch (error) {
    showError('Not saved: ' + error.message);
  }
}

async function start() {
  const session = await (await request('/api/session', {})).json();
  annotate.names = session.landmarks;
  annotate.items = session.items;
  annotate.placed = session.items.map((item) => Object.assign({}, item.landmarks));
  // The first scan travels while the WebGL context starts, which takes a second or more with
  // software rendering.
  const firstItem = fetchItem(0);
  annotate.viewer = new VarenSceneViewer(element('canvas'));
  const select = element('scan');
  session.items.forEach((item, i) => {
    const option = document.createElement('option');
    option.value = String(i);
    option.textContent = (i + 1) + '/' + session.items.length + ' ' + (item.frame || item.scan);
    select.appendChild(option);
  });
  select.onchange = () => openItem(Number(select.value)).catch((error) => showError(error.message));
  const step = (by) => openItem((annotate.current + by + annotate.items.length) % annotate.items.length)
                            .catch((error) => showError(error.message));
  element('previous').onclick = () => step(-1);
  element('next').onclick = () => step(1);
  element('save').onclick = save;
  element('show-points').onchange = (event) => annotate.viewer.setVisible('points', event.target.checked);
  element('show-mesh').onchange = (event) => annotate.viewer.setVisible('mesh', event.target.checked);
  annotate.viewer.onClick = place;
  window.addEventListener('resize', () => annotate.viewer.render());
  // Leaving with unsaved landmarks asks first.
  window.addEventListener('beforeunload', (event) => {
    if (annotate.unsaved.size > 0) event.preventDefault();
  });
  await openItem(0, firstItem);
}

annotate.ready = start().catch((error) => {
  showError(error.message);
  element('status').textContent = 'not loaded';
});
