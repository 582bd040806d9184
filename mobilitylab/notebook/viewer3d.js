/* mobilitylab 3-D viewer: shows a PosedScene (mobilitylab.viz.threejs) with three.js.
 * Defines window.mlabView3d(root) once; every view calls it for its own root element.
 * three.js comes from window.MLAB_THREE: on the website from _static/three/three-mlab.min.js (found next to
 * the page's Sphinx documentation_options.js), in Jupyter from mobilitylab.notebook.viewer3d.load_library().
 * The camera belongs to the reader: slider moves only re-pose the bodies.
 */
(function () {
  if (window.mlabView3d) return;
  const SVGNS = 'http://www.w3.org/2000/svg';
  const LIB = 'three/three-mlab.min.js';

  function bytes(b64) {
    const s = atob(b64), out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out.buffer;
  }
  const f32 = b64 => new Float32Array(bytes(b64));
  const i16 = b64 => new Int16Array(bytes(b64));
  const u16 = b64 => new Uint16Array(bytes(b64));
  const u32 = b64 => new Uint32Array(bytes(b64));
  const fmt = (v, d) => (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : v).toFixed(d).replace('-', '\u2212');

  function withThree(cb, fail) {
    if (window.MLAB_THREE) { cb(window.MLAB_THREE); return; }
    const w = window.__mlabThree = window.__mlabThree || {waiting: [], started: false};
    w.waiting.push([cb, fail]);
    if (w.started) return;
    w.started = true;
    const done = ok => {
      const list = w.waiting.splice(0);
      list.forEach(([c, f]) => (ok && window.MLAB_THREE) ? c(window.MLAB_THREE) : f());
      w.started = false;
    };
    const opts = document.querySelector('script[src*="documentation_options.js"]');
    if (opts) {                      // the website: _static/ holds the vendored bundle
      const el = document.createElement('script');
      el.src = new URL(LIB, opts.src).href;
      el.onload = () => done(true);
      el.onerror = () => done(false);
      document.head.appendChild(el);
    } else {                         // Jupyter: the library cell may still be running
      const t0 = Date.now();
      const poll = () => window.MLAB_THREE ? done(true) : (Date.now() - t0 > 20000 ? done(false) : setTimeout(poll, 100));
      poll();
    }
  }

  function el(tag, attrs, parent, text) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function svg(tag, attrs, parent, text) {
    const e = document.createElementNS(SVGNS, tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function makePlot(box, plot) {
    const W = 560, H = 250, L = 64, R = 12, T = 12, B = 48;
    const s = svg('svg', {viewBox: `0 0 ${W} ${H}`, role: 'img', class: 'mlab3d-plot-svg',
                          'aria-label': `${plot.ylabel} against ${plot.xlabel}`}, box);
    const [x0, x1] = plot.xlim, [y0, y1] = plot.ylim;
    const X = x => L + (x - x0) / (x1 - x0) * (W - L - R);
    const Y = y => H - B - (y - y0) / (y1 - y0) * (H - T - B);
    const g = svg('g', {'font-size': 14, 'font-family': 'sans-serif', fill: '#222'}, s);
    svg('rect', {x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#888'}, g);
    plot.xticks.forEach(v => {
      svg('line', {x1: X(v), x2: X(v), y1: T, y2: H - B, stroke: '#e4e4e4'}, g);
      svg('text', {x: X(v), y: H - B + 18, 'text-anchor': 'middle'}, g, fmt(v, Number.isInteger(v) ? 0 : 1));
    });
    plot.yticks.forEach(v => {
      svg('line', {x1: L, x2: W - R, y1: Y(v), y2: Y(v), stroke: '#e4e4e4'}, g);
      svg('text', {x: L - 6, y: Y(v) + 5, 'text-anchor': 'end'}, g, fmt(v, Number.isInteger(v) ? 0 : 1));
    });
    svg('text', {x: (L + W - R) / 2, y: H - 8, 'text-anchor': 'middle'}, g, plot.xlabel);
    svg('text', {x: 16, y: (T + H - B) / 2, 'text-anchor': 'middle',
                 transform: `rotate(-90 16 ${(T + H - B) / 2})`}, g, plot.ylabel);
    const groups = plot.groups.map(curves => {
      const gg = svg('g', {display: 'none'}, s);
      curves.forEach((c, k) => {
        const xy = f32(c.xy), pts = [];
        for (let i = 0; i < xy.length; i += 2) pts.push(X(xy[i]).toFixed(1) + ',' + Y(xy[i + 1]).toFixed(1));
        svg('polyline', {points: pts.join(' '), fill: 'none', stroke: c.color, 'stroke-width': 2.2,
                         'stroke-dasharray': c.dashed ? '7 4' : 'none'}, gg);
        svg('line', {x1: L + 12, x2: L + 40, y1: T + 18 + 20 * k, y2: T + 18 + 20 * k, stroke: c.color,
                     'stroke-width': 2.2, 'stroke-dasharray': c.dashed ? '7 4' : 'none'}, gg);
        svg('text', {x: L + 46, y: T + 23 + 20 * k, 'font-size': 14, 'font-family': 'sans-serif'}, gg, c.label);
      });
      return gg;
    });
    const markers = plot.markerColors.map(c => svg('circle', {r: 6, fill: c, stroke: '#fff', 'stroke-width': 1.5}, s));
    const fg = u16(plot.frameGroup), mk = f32(plot.markers), M = plot.nMarkers;
    let shown = -1;
    return f => {
      if (fg[f] !== shown) {
        if (shown >= 0) groups[shown].setAttribute('display', 'none');
        shown = fg[f];
        groups[shown].setAttribute('display', 'inline');
      }
      markers.forEach((m, k) => {
        m.setAttribute('cx', X(mk[2 * (f * M + k)]).toFixed(1));
        m.setAttribute('cy', Y(mk[2 * (f * M + k) + 1]).toFixed(1));
      });
    };
  }

  function build(T, root, data) {
    const stage = root.querySelector('.mlab3d-stage');
    const labelLayer = root.querySelector('.mlab3d-labels');
    const W = Math.max(stage.clientWidth, 320), H = Math.max(stage.clientHeight, 240);
    const renderer = new T.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setSize(W, H);
    renderer.domElement.setAttribute('aria-label', data.title + ': drag to turn, wheel to zoom');
    renderer.domElement.setAttribute('role', 'img');
    renderer.domElement.classList.add('mlab3d-canvas');
    stage.insertBefore(renderer.domElement, labelLayer);
    const scene = new T.Scene();
    scene.background = new T.Color(0xffffff);
    const camera = new T.PerspectiveCamera(32, W / H, 0.01, 1000);
    camera.up.set(0, 0, 1);
    scene.add(new T.HemisphereLight(0xffffff, 0x8a8a8a, 1.6));
    const sun = new T.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 3);
    camera.add(sun);
    scene.add(camera);

    const groups = [], labels = [];
    data.bodies.forEach(body => {
      const g = new T.Group();
      body.parts.forEach(p => {
        const geo = new T.BufferGeometry();
        geo.setAttribute('position', new T.BufferAttribute(f32(p.pos), 3));
        geo.setIndex(new T.BufferAttribute(p.idx32 ? u32(p.idx) : u16(p.idx), 1));
        const mat = new T.MeshStandardMaterial({color: new T.Color(p.color), flatShading: true, metalness: 0.0,
                                                roughness: 0.75, side: T.DoubleSide,
                                                transparent: p.opacity < 1, opacity: p.opacity,
                                                depthWrite: p.opacity >= 1});
        g.add(new T.Mesh(geo, mat));
      });
      scene.add(g);
      groups.push(g);
      body.labels.forEach(([text, x, y, z, kind]) => {
        const div = el('div', {class: 'mlab3d-label mlab3d-' + kind}, labelLayer, text);
        if (kind === 'body') div.style.background = body.color;
        labels.push({div: div, group: g, p: new T.Vector3(x, y, z)});
      });
    });
    const Q = i16(data.q), Tr = i16(data.t), nb = data.bodies.length, ts = data.tscale / 32767;
    function pose(f) {
      for (let b = 0; b < nb; b++) {
        const k = f * nb + b;
        groups[b].quaternion.set(Q[4 * k] / 32767, Q[4 * k + 1] / 32767, Q[4 * k + 2] / 32767, Q[4 * k + 3] / 32767)
          .normalize();
        groups[b].position.set(Tr[3 * k] * ts, Tr[3 * k + 1] * ts, Tr[3 * k + 2] * ts);
      }
    }

    const v = new T.Vector3();
    function render() {
      renderer.render(scene, camera);
      const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
      labels.forEach(l => {
        l.group.updateMatrixWorld();
        v.copy(l.p).applyMatrix4(l.group.matrixWorld).project(camera);
        const hidden = v.z > 1 || v.z < -1;
        l.div.style.display = hidden ? 'none' : '';
        l.div.style.transform = `translate(${((v.x + 1) / 2 * w).toFixed(1)}px, ${((1 - v.y) / 2 * h).toFixed(1)}px)` +
          ' translate(-50%, -50%)';
      });
    }

    // controls and readout
    const panel = root.querySelector('.mlab3d-controls');
    const strides = [];
    let stride = 1;
    for (let i = data.controls.length - 1; i >= 0; i--) { strides[i] = stride; stride *= data.controls[i].values.length; }
    const index = data.controls.map(c => c.initial);
    const valueText = c => i => c.kind === 'select' ? `${c.label} ${fmt(c.values[i], c.decimals)}`
      : `${c.label} = ${fmt(c.values[i], c.decimals)}${c.unit}`;
    const inputs = data.controls.map((c, ci) => {
      const row = el('div', {class: 'mlab3d-control'}, panel);
      const id = root.id + '-' + c.key;
      el('label', {for: id}, row, c.kind === 'select' ? c.label : c.label + (c.unit ? ` [${c.unit}]` : ''));
      const text = valueText(c);
      let input, out;
      if (c.kind === 'select') {
        input = el('select', {id: id, 'data-key': c.key}, row);
        c.values.forEach((val, i) => el('option', {value: i}, input, text(i)));
        input.value = String(c.initial);
      } else {
        input = el('input', {id: id, type: 'range', min: 0, max: c.values.length - 1, step: 1, value: c.initial,
                             'data-key': c.key}, row);
        out = el('output', {for: id}, row);
      }
      const set = () => {
        const i = +input.value;
        index[ci] = i;
        input.setAttribute('aria-valuetext', text(i));
        if (out) out.textContent = fmt(c.values[i], c.decimals) + c.unit;
      };
      // JupyterLab's notebook handles arrow keys on the document (and cancels them): keep them for the slider
      input.addEventListener('keydown', e => e.stopPropagation());
      input.addEventListener('input', () => { set(); show(); });
      input.addEventListener('change', () => { set(); show(); });
      set();
      return input;
    });
    const readout = root.querySelector('.mlab3d-readout');
    const rvals = data.readouts.map(r => f32(r.values));
    const rspans = data.readouts.map(r => el('span', {class: 'mlab3d-value'}, readout));
    const plotUpdate = data.plot ? makePlot(root.querySelector('.mlab3d-plot'), data.plot) : null;

    let frame = -1;
    function show() {
      const f = index.reduce((s, i, k) => s + i * strides[k], 0);
      if (f === frame) return;
      frame = f;
      pose(f);
      data.readouts.forEach((r, k) => {
        rspans[k].textContent = `${r.label} = ${fmt(rvals[k][f], r.decimals)}${r.unit}`;
      });
      if (plotUpdate) plotUpdate(f);
      render();
      root.dataset.frame = String(f);
    }

    // camera: fitted once to the first pose, then the reader's
    show();
    const box = new T.Box3();
    groups.forEach(g => box.expandByObject(g));
    const sphere = box.getBoundingSphere(new T.Sphere());
    const [az, el_] = data.view.map(d => d * Math.PI / 180);
    const dist = sphere.radius / Math.sin(camera.fov * Math.PI / 360) / (data.zoom || 1);
    camera.position.set(sphere.center.x + dist * Math.cos(el_) * Math.cos(az),
                        sphere.center.y + dist * Math.cos(el_) * Math.sin(az),
                        sphere.center.z + dist * Math.sin(el_));
    camera.near = dist / 100;
    camera.far = dist * 10;
    camera.updateProjectionMatrix();
    const controls = new T.OrbitControls(camera, renderer.domElement);
    controls.target.copy(sphere.center);
    controls.update();
    controls.addEventListener('change', render);
    render();

    if (window.ResizeObserver) {
      new ResizeObserver(() => {
        const w = Math.max(stage.clientWidth, 320), h = Math.max(stage.clientHeight, 240);
        if (Math.abs(w - renderer.domElement.clientWidth) < 1 && Math.abs(h - renderer.domElement.clientHeight) < 1) return;
        renderer.setSize(w, h);
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
        render();
      }).observe(stage);
    }
    root.querySelector('.mlab3d-status').textContent = '';
    root.__mlab3d = {camera: camera, controls: controls, renderer: renderer, inputs: inputs, show: show};
    root.dataset.ready = 'true';
  }

  window.mlabView3d = function (root) {
    const data = JSON.parse(root.querySelector('script.mlab3d-data').textContent);
    withThree(T => {
      try {
        build(T, root, data);
      } catch (err) {
        root.querySelector('.mlab3d-status').textContent = '3-D view failed: ' + err.message;
        root.dataset.ready = 'error';
        throw err;
      }
    }, () => {
      root.querySelector('.mlab3d-status').textContent =
        'three.js did not load: on the website it is _static/' + LIB +
        '; in Jupyter run mobilitylab.notebook.viewer3d.load_library() in a cell above.';
      root.dataset.ready = 'error';
    });
  };
})();
