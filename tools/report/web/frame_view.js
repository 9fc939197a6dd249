// The report's interactive 3D views (frame_view.h): each div.view3d holds a canvas, the
// scan and mesh toggles and its data (base64 little-endian arrays in a JSON script element). A view gets
// its WebGL context while it is on screen and gives it back when scrolled away, since a browser
// keeps only about sixteen contexts alive and a report may have many views.
'use strict';

function varenOpenFrameView(view) {
  const data = JSON.parse(view.querySelector('script.view-data').textContent);
  const old = view.querySelector('.view-canvas'), canvas = document.createElement('canvas');
  canvas.className = old.className;
  canvas.style.cssText = old.style.cssText;
  old.replaceWith(canvas);
  const viewer = new VarenSceneViewer(canvas);
  const bytes = VarenSceneViewer.decodeBase64;
  viewer.setPoints(new Float32Array(bytes(data.points)));
  const faces = bytes(data.faces);
  viewer.setMesh(new Float32Array(bytes(data.vertices)), data.wide_indices ? new Uint32Array(faces) : new Uint16Array(faces),
                 new Uint8Array(bytes(data.colors)));
  if (view.camera) Object.assign(viewer, view.camera);
  for (const layer of ['points', 'mesh']) {
    const toggle = view.querySelector('input.show-' + layer);
    viewer.setVisible(layer, toggle.checked);
    toggle.onchange = () => viewer.setVisible(layer, toggle.checked);
  }
  view.viewer = viewer;
}

function varenCloseFrameView(view) {
  const viewer = view.viewer;
  if (!viewer) return;
  view.camera = {yaw: viewer.yaw, pitch: viewer.pitch, zoom: viewer.zoom};
  const lose = viewer.gl.getExtension('WEBGL_lose_context');
  if (lose) lose.loseContext();
  view.viewer = null;
}

window.addEventListener('load', () => {
  const observer = new IntersectionObserver((entries) => {
    for (const entry of entries) {
      if (entry.isIntersecting && !entry.target.viewer) varenOpenFrameView(entry.target);
      if (!entry.isIntersecting) varenCloseFrameView(entry.target);
    }
  }, {rootMargin: '200px'});
  for (const view of document.querySelectorAll('div.view3d')) observer.observe(view);
});
