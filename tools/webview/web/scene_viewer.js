// VarenSceneViewer: a WebGL 1 view of one scene, written for the toolkit's pages so they need
// nothing from the network: a point cloud, an optional triangle mesh with per-vertex colours, and
// marker points drawn on top. Left-drag orbits around the scene's centre (y up, as the model
// frame), the wheel zooms. Coordinates are whatever unit the caller uses; only ratios matter.
'use strict';

class VarenSceneViewer {
  // Points drawn at most while the view turns.
  static get kMovingPoints() {
    return 60000;
  }

  // `canvas`: the canvas element to draw into. Throws when the browser has no WebGL.
  constructor(canvas) {
    this.canvas = canvas;
    const gl = canvas.getContext('webgl', {antialias: false, preserveDrawingBuffer: true});
    if (!gl) throw new Error('this browser has no WebGL');
    this.gl = gl;
    this.uint32Indices = gl.getExtension('OES_element_index_uint') !== null;
    this.pointProgram = this.program_(
        'attribute vec3 position; attribute vec3 color; uniform mat4 mvp; uniform float size; varying vec3 tint;' +
            'void main() { gl_Position = mvp * vec4(position, 1.0); gl_PointSize = size; tint = color; }',
        'precision mediump float; varying vec3 tint; void main() { gl_FragColor = vec4(tint, 1.0); }');
    // Head-light shading: the normal's component towards the camera, two-sided.
    this.meshProgram = this.program_(
        'attribute vec3 position; attribute vec3 normal; attribute vec3 color; uniform mat4 mvp; uniform mat4 view;' +
            'varying vec3 tint; varying vec3 n;' +
            'void main() { gl_Position = mvp * vec4(position, 1.0); n = (view * vec4(normal, 0.0)).xyz; tint = color; }',
        'precision mediump float; varying vec3 tint; varying vec3 n;' +
            'void main() { float light = 0.35 + 0.65 * abs(normalize(n).z); gl_FragColor = vec4(tint * light, 1.0); }');
    this.points = null;
    this.mesh = null;
    this.markers = null;
    this.show = {points: true, mesh: true};
    this.pointSize = 2.0;
    this.pointColor = [0.35, 0.42, 0.52];
    this.yaw = 0.0;
    this.pitch = 0.15;
    this.zoom = 1.0;
    this.center = [0, 0, 0];
    this.radius = 1.0;
    this.attachMouse_();
  }

  // `positions`: Float32Array of x, y, z per point. Frames the camera on the points.
  setPoints(positions) {
    const count = positions.length / 3;
    this.points = {positions: positions, count: count, buffer: this.buffer_(positions)};
    // While the view turns, a large cloud is drawn from an even subset, so that dragging stays
    // fluid with software rendering; the full cloud is drawn when the mouse is released.
    const stride = Math.ceil(count / VarenSceneViewer.kMovingPoints);
    if (stride > 1) {
      const subset = new Float32Array(3 * Math.ceil(count / stride));
      for (let i = 0, j = 0; i < count; i += stride, ++j) subset.set(positions.subarray(3 * i, 3 * i + 3), 3 * j);
      this.points.moving = {buffer: this.buffer_(subset), count: subset.length / 3};
    }
    this.frame_(positions);
    this.render();
  }

  // `positions`: Float32Array (x, y, z per vertex); `indices`: Uint16Array or Uint32Array (3 per
  // triangle); `colors`: Uint8Array (r, g, b per vertex, 0-255) or null for a flat grey.
  setMesh(positions, indices, colors) {
    const gl = this.gl;
    if (indices instanceof Uint32Array && !this.uint32Indices) throw new Error('this WebGL has no 32-bit indices');
    const count = positions.length / 3;
    const rgb = new Float32Array(count * 3);
    for (let i = 0; i < rgb.length; ++i) rgb[i] = colors ? colors[i] / 255 : 0.78;
    const elements = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, elements);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
    this.mesh = {
      positions: this.buffer_(positions),
      normals: this.buffer_(VarenSceneViewer.vertexNormals(positions, indices)),
      colors: this.buffer_(rgb),
      elements: elements,
      indexCount: indices.length,
      indexType: indices instanceof Uint32Array ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT,
    };
    if (!this.points) this.frame_(positions);
    this.render();
  }

  // `markers`: [{position: [x, y, z], color: [r, g, b] in 0-1}], drawn as large points over everything.
  setMarkers(markers) {
    const positions = new Float32Array(markers.length * 3), colors = new Float32Array(markers.length * 3);
    markers.forEach((m, i) => {
      positions.set(m.position, 3 * i);
      colors.set(m.color, 3 * i);
    });
    this.markers = {count: markers.length, positions: this.buffer_(positions), colors: this.buffer_(colors)};
    this.render();
  }

  setVisible(layer, visible) {
    this.show[layer] = visible;
    this.render();
  }

  // Turns the camera to look at the scene's centre from the direction `toward` (a vector from
  // the centre; its vertical part sets the pitch).
  lookFrom(toward) {
    const horizontal = Math.hypot(toward[0], toward[2]);
    this.yaw = Math.atan2(toward[0], toward[2]);
    this.pitch = Math.atan2(toward[1], horizontal);
    this.render();
  }

  // Model-view-projection of the current camera, column-major.
  matrices_() {
    const aspect = this.canvas.width / this.canvas.height;
    const distance = 2.6 * this.radius / this.zoom;
    const near = Math.max(distance - 2 * this.radius, distance * 0.01), far = distance + 2 * this.radius;
    const view = VarenSceneViewer.multiply(
        VarenSceneViewer.translation([0, 0, -distance]),
        VarenSceneViewer.multiply(
            VarenSceneViewer.rotationX(this.pitch),
            VarenSceneViewer.multiply(VarenSceneViewer.rotationY(-this.yaw),
                                      VarenSceneViewer.translation(this.center.map((c) => -c)))));
    const projection = VarenSceneViewer.perspective(35 * Math.PI / 180, aspect, near, far);
    return {view: view, mvp: VarenSceneViewer.multiply(projection, view)};
  }

  // Canvas pixel (x right, y down, CSS pixels) of a scene point, and its distance along the view.
  project(point) {
    const m = this.matrices_().mvp;
    const x = m[0] * point[0] + m[4] * point[1] + m[8] * point[2] + m[12];
    const y = m[1] * point[0] + m[5] * point[1] + m[9] * point[2] + m[13];
    const w = m[3] * point[0] + m[7] * point[1] + m[11] * point[2] + m[15];
    const rect = this.canvas.getBoundingClientRect();
    return {x: (x / w * 0.5 + 0.5) * rect.width, y: (0.5 - y / w * 0.5) * rect.height, depth: w};
  }

  // The index of the scan point under canvas pixel (x, y) (CSS pixels), or -1: among the points
  // within `radius` pixels, those on the visible surface (within `depthTolerance` scene units of
  // the nearest one, so a point behind the surface is never picked), the closest on screen.
  pick(x, y, radius = 8, depthTolerance = 0.03 * this.radius) {
    if (!this.points) return -1;
    const m = this.matrices_().mvp, p = this.points.positions, rect = this.canvas.getBoundingClientRect();
    const sx = 0.5 * rect.width, sy = 0.5 * rect.height;
    const candidates = [];
    let nearest = Infinity;
    for (let i = 0; i < this.points.count; ++i) {
      const px = p[3 * i], py = p[3 * i + 1], pz = p[3 * i + 2];
      const w = m[3] * px + m[7] * py + m[11] * pz + m[15];
      if (w <= 0) continue;
      const dx = ((m[0] * px + m[4] * py + m[8] * pz + m[12]) / w + 1) * sx - x;
      const dy = (1 - (m[1] * px + m[5] * py + m[9] * pz + m[13]) / w) * sy - y;
      const d2 = dx * dx + dy * dy;
      if (d2 > radius * radius) continue;
      candidates.push([i, w, d2]);
      nearest = Math.min(nearest, w);
    }
    let best = -1, bestD2 = Infinity;
    for (const [i, w, d2] of candidates) {
      if (w <= nearest + depthTolerance && d2 < bestD2) {
        best = i;
        bestD2 = d2;
      }
    }
    return best;
  }

  // Draws the scene; `moving`: the view is being turned (the point subset of setPoints).
  render(moving = false) {
    const gl = this.gl;
    const width = Math.round(this.canvas.clientWidth * (window.devicePixelRatio || 1));
    const height = Math.round(this.canvas.clientHeight * (window.devicePixelRatio || 1));
    if (width > 0 && height > 0 && (this.canvas.width !== width || this.canvas.height !== height)) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const {view, mvp} = this.matrices_();
    if (this.mesh && this.show.mesh) {
      const program = this.meshProgram;
      gl.useProgram(program);
      gl.uniformMatrix4fv(gl.getUniformLocation(program, 'mvp'), false, mvp);
      gl.uniformMatrix4fv(gl.getUniformLocation(program, 'view'), false, view);
      this.attribute_(program, 'position', this.mesh.positions);
      this.attribute_(program, 'normal', this.mesh.normals);
      this.attribute_(program, 'color', this.mesh.colors);
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.mesh.elements);
      gl.drawElements(gl.TRIANGLES, this.mesh.indexCount, this.mesh.indexType, 0);
    }
    const program = this.pointProgram;
    gl.useProgram(program);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, 'mvp'), false, mvp);
    if (this.points && this.show.points) {
      const drawn = moving && this.points.moving ? this.points.moving : this.points;
      gl.uniform1f(gl.getUniformLocation(program, 'size'), this.pointSize);
      this.attribute_(program, 'position', drawn.buffer);
      this.constant_(program, 'color', this.pointColor);
      gl.drawArrays(gl.POINTS, 0, drawn.count);
    }
    if (this.markers && this.markers.count > 0) {
      gl.disable(gl.DEPTH_TEST);
      gl.uniform1f(gl.getUniformLocation(program, 'size'), 11.0);
      this.attribute_(program, 'position', this.markers.positions);
      this.attribute_(program, 'color', this.markers.colors);
      gl.drawArrays(gl.POINTS, 0, this.markers.count);
    }
  }

  // Frames per second of `frames` renders, each turning the view by one degree and waiting for
  // the GPU (a one-pixel read), so the figure is what rotating the view achieves; `moving` as in
  // render (true: what dragging draws).
  measureRotation(frames, moving = false) {
    const pixel = new Uint8Array(4), started = performance.now();
    for (let i = 0; i < frames; ++i) {
      this.yaw += Math.PI / 180;
      this.render(moving);
      this.gl.readPixels(0, 0, 1, 1, this.gl.RGBA, this.gl.UNSIGNED_BYTE, pixel);
    }
    return frames / ((performance.now() - started) / 1000);
  }

  // Area-weighted vertex normals of a triangle list.
  static vertexNormals(positions, indices) {
    const normals = new Float32Array(positions.length);
    for (let t = 0; t < indices.length; t += 3) {
      const a = 3 * indices[t], b = 3 * indices[t + 1], c = 3 * indices[t + 2];
      const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
      const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
      const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      for (const v of [a, b, c]) {
        normals[v] += nx;
        normals[v + 1] += ny;
        normals[v + 2] += nz;
      }
    }
    return normals;
  }

  static multiply(a, b) {
    const out = new Float32Array(16);
    for (let column = 0; column < 4; ++column) {
      for (let row = 0; row < 4; ++row) {
        let sum = 0;
        for (let k = 0; k < 4; ++k) sum += a[k * 4 + row] * b[column * 4 + k];
        out[column * 4 + row] = sum;
      }
    }
    return out;
  }

  static translation(t) {
    return new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t[0], t[1], t[2], 1]);
  }

  static rotationX(angle) {
    const c = Math.cos(angle), s = Math.sin(angle);
    return new Float32Array([1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 0, 0, 1]);
  }

  static rotationY(angle) {
    const c = Math.cos(angle), s = Math.sin(angle);
    return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 0, 0, 1]);
  }

  static perspective(fovY, aspect, near, far) {
    const f = 1 / Math.tan(fovY / 2), depth = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * depth, -1, 0, 0, 2 * far * near * depth, 0]);
  }

  // Base64 text to an ArrayBuffer, for data embedded in a page.
  static decodeBase64(text) {
    const binary = atob(text), bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
    return bytes.buffer;
  }

  frame_(positions) {
    const low = [Infinity, Infinity, Infinity], high = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < positions.length; i += 3) {
      for (let c = 0; c < 3; ++c) {
        low[c] = Math.min(low[c], positions[i + c]);
        high[c] = Math.max(high[c], positions[i + c]);
      }
    }
    this.center = low.map((l, c) => 0.5 * (l + high[c]));
    this.radius = Math.max(0.5 * Math.hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]), 1e-9);
  }

  buffer_(array) {
    const gl = this.gl, buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
    return buffer;
  }

  attribute_(program, name, buffer) {
    const gl = this.gl, location = gl.getAttribLocation(program, name);
    if (location < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.enableVertexAttribArray(location);
    gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
  }

  // One value for every vertex of the next draw.
  constant_(program, name, value) {
    const gl = this.gl, location = gl.getAttribLocation(program, name);
    if (location < 0) return;
    gl.disableVertexAttribArray(location);
    gl.vertexAttrib3fv(location, value);
  }

  program_(vertexSource, fragmentSource) {
    const gl = this.gl, program = gl.createProgram();
    for (const [type, source] of [[gl.VERTEX_SHADER, vertexSource], [gl.FRAGMENT_SHADER, fragmentSource]]) {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
      gl.attachShader(program, shader);
    }
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
    return program;
  }

  // Left-drag orbits, the wheel zooms; a press released without moving is a click, passed to
  // `onClick(x, y)` (canvas CSS pixels) when set.
  attachMouse_() {
    let drag = null;
    this.canvas.addEventListener('mousedown', (event) => {
      if (event.button === 0) drag = {x: event.clientX, y: event.clientY, moved: false};
    });
    window.addEventListener('mousemove', (event) => {
      if (!drag) return;
      const dx = event.clientX - drag.x, dy = event.clientY - drag.y;
      if (!drag.moved && Math.hypot(dx, dy) < 4) return;
      drag.moved = true;
      this.yaw -= dx * 0.01;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + dy * 0.01));
      drag.x = event.clientX;
      drag.y = event.clientY;
      this.render(true);
    });
    window.addEventListener('mouseup', (event) => {
      if (drag && !drag.moved && this.onClick) {
        const rect = this.canvas.getBoundingClientRect();
        this.onClick(event.clientX - rect.left, event.clientY - rect.top);
      }
      if (drag && drag.moved) this.render();
      drag = null;
    });
    this.canvas.addEventListener('wheel', (event) => {
      event.preventDefault();
      this.zoom = Math.max(0.3, Math.min(20, this.zoom * Math.exp(-event.deltaY * 0.001)));
      this.render();
    }, {passive: false});
  }
}
