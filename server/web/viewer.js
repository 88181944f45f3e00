// A small WebGL 1 viewer for triangle meshes, point sets and labelled axes, with an orbit
// camera (drag: rotate, shift-drag or right-drag: pan, wheel: zoom, double-click: reset).
// It draws only when something changed, so a large mesh costs nothing while idle.
"use strict";

const Viewer = (() => {
  const MESH_VERTEX = `
    attribute vec3 position; attribute vec3 normal; attribute vec3 colour;
    uniform mat4 view; uniform mat4 projection;
    varying vec3 v_normal; varying vec3 v_colour;
    void main() {
      v_normal = mat3(view) * normal; v_colour = colour;
      gl_Position = projection * view * vec4(position, 1.0);
    }`;
  const MESH_FRAGMENT = `
    precision mediump float;
    uniform float alpha;
    varying vec3 v_normal; varying vec3 v_colour;
    void main() {
      // Two-sided headlight shading: the light sits at the eye.
      float light = 0.35 + 0.65 * abs(normalize(v_normal).z);
      gl_FragColor = vec4(v_colour * light, alpha);
    }`;
  const FLAT_VERTEX = `
    attribute vec3 position; attribute vec3 colour;
    uniform mat4 view; uniform mat4 projection; uniform float point_size;
    varying vec3 v_colour;
    void main() {
      v_colour = colour; gl_PointSize = point_size;
      gl_Position = projection * view * vec4(position, 1.0);
      gl_Position.z -= 0.002 * gl_Position.w; // drawn over the surface they lie on
    }`;
  const FLAT_FRAGMENT = `
    precision mediump float;
    varying vec3 v_colour;
    void main() { gl_FragColor = vec4(v_colour, 1.0); }`;

  function compile(gl, vertexSource, fragmentSource) {
    const program = gl.createProgram();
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

  // Column-major 4x4 matrices, as WebGL takes them.
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), d = near - far;
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / d, -1, 0, 0, (2 * far * near) / d, 0];
  }

  // The camera looks at `target` from `distance` away, turned by yaw about +z and tilted by pitch.
  function orbitView(camera) {
    const { yaw, pitch, distance, target } = camera;
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const back = [cp * sy, -cp * cy, sp]; // from target to eye
    const right = [cy, sy, 0];
    const up = [-sp * sy, sp * cy, cp];
    const eye = target.map((t, i) => t + distance * back[i]);
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return [
      right[0], up[0], back[0], 0,
      right[1], up[1], back[1], 0,
      right[2], up[2], back[2], 0,
      -dot(right, eye), -dot(up, eye), -dot(back, eye), 1,
    ];
  }

  function transform(m, p) {
    const x = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12];
    const y = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13];
    const z = m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14];
    const w = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
    return [x / w, y / w, z / w];
  }

  function faceNormal(a, b, c) {
    const u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]], v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    const length = Math.hypot(n[0], n[1], n[2]) || 1;
    return n.map((x) => x / length);
  }

  class Viewer {
    // `canvas`: the element to draw on; `overlay`: a positioned element for the axis labels.
    constructor(canvas, overlay) {
      this.canvas = canvas;
      this.overlay = overlay;
      const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
      if (!gl) throw new Error("this browser has no WebGL");
      this.gl = gl;
      this.meshProgram = compile(gl, MESH_VERTEX, MESH_FRAGMENT);
      this.flatProgram = compile(gl, FLAT_VERTEX, FLAT_FRAGMENT);
      this.layers = [];
      this.labels = [];
      this.bounds = null;
      this.camera = null;
      this.pending = false;
      this.listen();
      new ResizeObserver(() => this.redraw()).observe(canvas);
    }

    // A triangle mesh; `colours` is one [r, g, b] per triangle (0..1), or one colour for all.
    addMesh(vertices, triangles, colours, alpha = 1) {
      const count = triangles.length * 3;
      const position = new Float32Array(3 * count), normal = new Float32Array(3 * count);
      const colour = new Float32Array(3 * count);
      const perTriangle = Array.isArray(colours[0]);
      triangles.forEach((triangle, t) => {
        const corners = triangle.map((i) => vertices[i]);
        const n = faceNormal(...corners);
        const c = perTriangle ? colours[t] : colours;
        corners.forEach((p, k) => {
          const at = 9 * t + 3 * k;
          position.set(p, at);
          normal.set(n, at);
          colour.set(c, at);
        });
      });
      this.layers.push({ kind: "mesh", alpha, count, buffers: this.upload({ position, normal, colour }) });
      this.grow(vertices);
    }

    // Removes every mesh, point set and line (the camera and the labels stay).
    clearLayers() {
      for (const layer of this.layers) for (const buffer of Object.values(layer.buffers)) this.gl.deleteBuffer(buffer);
      this.layers = [];
    }

    // Points drawn as squares of `size` pixels.
    addPoints(points, colour, size) {
      const position = points.flat(), colours = points.flatMap(() => colour);
      this.layers.push({ kind: "points", size, count: points.length,
        buffers: this.upload({ position, colour: colours }) });
      this.grow(points);
    }

    // Line segments, given as pairs of points.
    addLines(segments, colour) {
      const position = segments.flat(2), colours = segments.flatMap(() => [colour, colour]).flat();
      this.layers.push({ kind: "lines", count: segments.length * 2, buffers: this.upload({ position, colour: colours }) });
    }

    // Three axes through `origin` across the bounds, each labelled with its name and unit.
    addAxes(names, unit, origin = [0, 0, 0]) {
      const { min, max } = this.bounds;
      const span = Math.max(...max.map((m, i) => m - min[i])) || 1;
      const axisColours = [[0.8, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.3, 0.85]];
      names.forEach((name, axis) => {
        const from = origin.slice(), to = origin.slice();
        from[axis] = Math.min(min[axis], origin[axis]) - 0.1 * span;
        to[axis] = Math.max(max[axis], origin[axis]) + 0.1 * span;
        this.addLines([[from, to]], axisColours[axis]);
        this.label(to, `${name} (${unit})`, "axis");
        this.label(from, `${from[axis].toPrecision(2)}`, "tick");
        const end = to.slice();
        end[axis] = max[axis];
        this.label(end, `${max[axis].toPrecision(2)}`, "tick");
      });
    }

    // A text label that follows the 3D point `at`.
    label(at, text, kind) {
      const element = document.createElement("span");
      element.className = `label ${kind}`;
      element.textContent = text;
      this.overlay.appendChild(element);
      this.labels.push({ at, element });
    }

    upload(arrays) {
      const gl = this.gl, buffers = {};
      for (const [name, data] of Object.entries(arrays)) {
        const buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, data instanceof Float32Array ? data : new Float32Array(data), gl.STATIC_DRAW);
        buffers[name] = buffer;
      }
      return buffers;
    }

    grow(points) {
      for (const p of points) {
        if (!this.bounds) this.bounds = { min: p.slice(), max: p.slice() };
        p.forEach((x, i) => {
          this.bounds.min[i] = Math.min(this.bounds.min[i], x);
          this.bounds.max[i] = Math.max(this.bounds.max[i], x);
        });
      }
    }

    // Back to the first view: the whole scene, seen from above at an angle.
    reset() {
      const { min, max } = this.bounds || { min: [-1, -1, -1], max: [1, 1, 1] };
      const centre = min.map((m, i) => (m + max[i]) / 2);
      const radius = Math.hypot(...max.map((m, i) => m - min[i])) / 2 || 1;
      this.camera = { yaw: -0.6, pitch: 0.55, distance: 2.1 * radius, radius, target: centre };
      this.redraw();
    }

    listen() {
      const canvas = this.canvas;
      let drag = null;
      canvas.addEventListener("contextmenu", (event) => event.preventDefault());
      canvas.addEventListener("pointerdown", (event) => {
        drag = { x: event.clientX, y: event.clientY, pan: event.shiftKey || event.button === 2 };
        canvas.setPointerCapture(event.pointerId);
      });
      canvas.addEventListener("pointermove", (event) => {
        if (!drag || !this.camera) return;
        const dx = event.clientX - drag.x, dy = event.clientY - drag.y;
        drag.x = event.clientX;
        drag.y = event.clientY;
        if (drag.pan) this.pan(dx, dy);
        else {
          this.camera.yaw -= dx * 0.01;
          this.camera.pitch = Math.max(-1.55, Math.min(1.55, this.camera.pitch + dy * 0.01));
        }
        this.redraw();
      });
      canvas.addEventListener("pointerup", () => { drag = null; });
      canvas.addEventListener("wheel", (event) => {
        event.preventDefault();
        if (!this.camera) return;
        this.camera.distance *= Math.exp(event.deltaY * 0.001);
        this.redraw();
      }, { passive: false });
      canvas.addEventListener("dblclick", () => this.reset());
    }

    // Moves the target in the view plane by a drag of (dx, dy) pixels.
    pan(dx, dy) {
      const { yaw, pitch, distance, target } = this.camera;
      const scale = (2 * distance * Math.tan(Math.PI / 8)) / this.canvas.clientHeight;
      const right = [Math.cos(yaw), Math.sin(yaw), 0];
      const up = [-Math.sin(pitch) * Math.sin(yaw), Math.sin(pitch) * Math.cos(yaw), Math.cos(pitch)];
      for (let i = 0; i < 3; i++) target[i] += scale * (-dx * right[i] + dy * up[i]);
    }

    redraw() {
      if (this.pending) return;
      this.pending = true;
      requestAnimationFrame(() => { this.pending = false; this.draw(); });
    }

    draw() {
      if (!this.camera) this.reset();
      const gl = this.gl, canvas = this.canvas, ratio = window.devicePixelRatio || 1;
      const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
      const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
      if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
      gl.viewport(0, 0, width, height);
      gl.clearColor(1, 1, 1, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      const { distance, radius } = this.camera;
      const view = orbitView(this.camera);
      const projection = perspective(Math.PI / 4, width / height, distance / 100, distance + 4 * radius);
      // Opaque layers first, then translucent meshes without depth writes.
      const ordered = [...this.layers].sort((a, b) => (a.alpha ?? 1) < (b.alpha ?? 1) ? 1 : -1);
      for (const layer of ordered) this.drawLayer(layer, view, projection);
      gl.depthMask(true);
      this.placeLabels(projection, view, width / ratio, height / ratio);
    }

    drawLayer(layer, view, projection) {
      const gl = this.gl;
      const program = layer.kind === "mesh" ? this.meshProgram : this.flatProgram;
      gl.useProgram(program);
      gl.uniformMatrix4fv(gl.getUniformLocation(program, "view"), false, view);
      gl.uniformMatrix4fv(gl.getUniformLocation(program, "projection"), false, projection);
      const used = [];
      for (const [name, buffer] of Object.entries(layer.buffers)) {
        const location = gl.getAttribLocation(program, name);
        if (location < 0) continue;
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.enableVertexAttribArray(location);
        gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
        used.push(location);
      }
      if (layer.kind === "mesh") {
        gl.uniform1f(gl.getUniformLocation(program, "alpha"), layer.alpha);
        gl.depthMask(layer.alpha >= 1);
        gl.drawArrays(gl.TRIANGLES, 0, layer.count);
      } else {
        gl.depthMask(true);
        gl.uniform1f(gl.getUniformLocation(program, "point_size"), layer.size || 1);
        gl.drawArrays(layer.kind === "points" ? gl.POINTS : gl.LINES, 0, layer.count);
      }
      for (const location of used) gl.disableVertexAttribArray(location);
    }

    placeLabels(projection, view, width, height) {
      const viewProjection = (p) => transform(projection, transform(view, p));
      for (const { at, element } of this.labels) {
        const [x, y, z] = viewProjection(at);
        element.style.display = z > 1 || z < -1 ? "none" : "";
        element.style.left = `${((x + 1) / 2) * width}px`;
        element.style.top = `${((1 - y) / 2) * height}px`;
      }
    }
  }

  return Viewer;
})();
