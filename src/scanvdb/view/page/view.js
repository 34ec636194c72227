// scanvdb view: the page. Keeps the view state, asks the server for frames (one at a time;
// input that arrives meanwhile is folded into the next request, so the newest state wins),
// at a reduced size while the user is moving things and at full size once input settles.
'use strict';

(() => {
  const token = new URLSearchParams(location.search).get('token') || '';
  const MODES = ['slice', 'xray', 'mip', 'iso', 'normals', 'phong'];
  const SETTLE_MS = 200;     // no input for this long: render at full size
  const BUDGET_MS = 45;      // render + encode time aimed at for interactive frames
  const MIN_SCALE = 0.125;

  const $ = (id) => document.getElementById(id);
  const img = $('frame');
  const client = Array.from(crypto.getRandomValues(new Uint8Array(8)),
                            (b) => b.toString(16).padStart(2, '0')).join('');

  let info = null;
  const state = {
    mode: 'phong', iso: 0.5, step: 0.02, axis: 'z', slice: 0, proj: 'ortho',
    az: 0, el: 0, zoom: 1, panx: 0, pany: 0, filter: 'bspline', gradient: 'auto', size: 512,
    window: '',
  };
  // What the tests and the status line read.
  const view = { state, frames: 0, reduced: 0, coarse: 0, dropped: 0, errors: 0, last: null, ready: false };
  window.scanvdbView = view;

  let seq = 0;
  let inflight = false;
  let pending = false;
  let lastInput = -Infinity;
  let settleTimer = null;
  let nsPerPixel = null;     // smoothed render + encode cost of interactive frames
  let currentUrl = null;

  function niceStep(range) {
    const raw = range / 50;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  const clean = (v) => Number(v.toPrecision(7));
  const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
  const axisIndex = () => 'xyz'.indexOf(state.axis);
  const sliceRange = () => [info.indexBox[0][axisIndex()], info.indexBox[1][axisIndex()]];

  function query(scale, extra) {
    const w = Math.max(1, Math.round(state.size * scale));
    const q = new URLSearchParams({
      token, mode: state.mode, iso: String(state.iso), w: String(w), h: String(w),
      proj: state.proj, az: String(state.az), el: String(state.el), zoom: String(state.zoom),
      panx: String(state.panx), pany: String(state.pany), axis: state.axis,
      slice: String(state.slice), filter: state.filter, gradient: state.gradient,
      window: state.window,
    });
    for (const [k, v] of Object.entries(extra || {})) q.set(k, v);
    return q;
  }

  function chooseScale() {
    if (nsPerPixel === null) return 0.5;
    const pixels = state.size * state.size;
    const s = Math.sqrt(BUDGET_MS * 1e6 / (nsPerPixel * pixels));
    return clamp(Math.floor(s * 16) / 16, MIN_SCALE, 1);
  }

  function fmt(v) { return Number(v).toPrecision(4).replace(/\.?0+$/, ''); }

  function showStatus(text, isError) {
    const el = $('status');
    el.textContent = text;
    el.classList.toggle('error', !!isError);
  }

  function statusLine() {
    const l = view.last;
    const parts = [
      `iso ${fmt(state.iso)}`, `step ${fmt(state.step)}`, `mode ${state.mode}`,
      l ? `frame ${l.size}${l.full ? '' : ` (reduced, level ${l.lod})`}` : 'frame -',
      l ? `${l.ms.toFixed(0)} ms/frame` : '- ms/frame',
      l ? `${l.mrays.toFixed(2)} Mrays/s` : '- Mrays/s',
      `az ${fmt(state.az)} el ${fmt(state.el)} zoom ${fmt(state.zoom)}`,
    ];
    if (state.mode === 'slice') parts.push(`slice ${state.axis}=${state.slice}`);
    if (['slice', 'xray', 'mip'].includes(state.mode)) parts.push(`window ${state.window || 'range'}`);
    return parts.join(' | ');
  }

  function syncControls() {
    $('mode').value = state.mode;
    if (document.activeElement !== $('window')) $('window').value = state.window;
    $('iso').value = String(state.iso);
    $('iso-out').textContent = fmt(state.iso);
    $('step-out').textContent = fmt(state.step);
    $('axis').value = state.axis;
    const [lo, hi] = sliceRange();
    $('slice').min = String(lo);
    $('slice').max = String(hi);
    $('slice').value = String(state.slice);
    $('slice-out').textContent = String(state.slice);
    $('proj').value = state.proj;
    $('filter').value = state.filter;
    $('gradient').value = state.gradient;
    $('size').value = String(state.size);
    img.style.width = img.style.height = `${state.size}px`;
    showStatus(statusLine());
  }

  // Every change of the view goes through here.
  function changed(interactive) {
    syncControls();
    if (interactive) {
      lastInput = performance.now();
      clearTimeout(settleTimer);
      settleTimer = setTimeout(() => requestFrame(), SETTLE_MS + 10);
    }
    requestFrame();
  }

  function requestFrame() {
    if (inflight) { pending = true; return; }
    send();
  }

  async function send() {
    inflight = true;
    pending = false;
    const active = performance.now() - lastInput < SETTLE_MS;
    const scale = active ? chooseScale() : 1;
    const full = scale === 1;
    // While the view moves, frames are smaller and come from the coarse copy of the volume.
    // (Slices always show the volume's own voxels.)
    const lod = full || state.mode === 'slice' ? 0 : info.previewLevel || 0;
    const q = query(scale, {
      client, seq: String(++seq), format: full ? 'png' : 'jpeg', lod: String(lod),
    });
    const t0 = performance.now();
    try {
      const res = await fetch('/api/frame?' + q.toString());
      if (res.status === 204) {
        view.dropped++;
      } else if (!res.ok) {
        view.errors++;
        showStatus(`error ${res.status}: ${(await res.text()).trim()}`, true);
      } else {
        const blob = await res.blob();
        const url = URL.createObjectURL(blob);
        img.src = url;
        await img.decode();
        if (currentUrl) URL.revokeObjectURL(currentUrl);
        currentUrl = url;
        const renderMs = parseFloat(res.headers.get('X-Render-Ms')) || 0;
        const encodeMs = parseFloat(res.headers.get('X-Encode-Ms')) || 0;
        const size = res.headers.get('X-Frame-Size') || '';
        const [w, h] = size.split('x').map(Number);
        if (!full && w * h > 0) {
          const ns = (renderMs + encodeMs) * 1e6 / (w * h);
          nsPerPixel = nsPerPixel === null ? ns : 0.5 * nsPerPixel + 0.5 * ns;
        }
        view.frames++;
        if (!full) view.reduced++;
        if (lod > 0) view.coarse++;
        view.last = {
          size, full, lod, ms: performance.now() - t0, renderMs, encodeMs,
          mrays: parseFloat(res.headers.get('X-Mrays')) || 0, seq: Number(q.get('seq')),
        };
        showStatus(statusLine());
        if (full && !pending) updateCommand();
      }
    } catch (e) {
      view.errors++;
      showStatus(`error: ${e}`, true);
    } finally {
      inflight = false;
    }
    if (pending) send();
  }

  async function updateCommand() {
    try {
      const res = await fetch('/api/command?' + query(1).toString());
      $('command').value = (await res.text()).trim();
    } catch (e) {
      $('command').value = `(no command: ${e})`;
    }
  }

  async function saveFull() {
    const res = await fetch('/api/frame?' + query(1, { format: 'png' }).toString());
    if (!res.ok) { showStatus(`save failed: ${(await res.text()).trim()}`, true); return; }
    const a = document.createElement('a');
    a.href = URL.createObjectURL(await res.blob());
    a.download = `scanvdb-view-${state.mode}.png`;
    document.body.appendChild(a);
    a.click();
    a.remove();
  }

  function resetCamera() {
    Object.assign(state, { az: 0, el: 0, zoom: 1, panx: 0, pany: 0 });
  }

  function setIso(v) { state.iso = clean(clamp(v, info.min, info.max)); }
  function setSlice(v) {
    const [lo, hi] = sliceRange();
    state.slice = clamp(Math.round(v), lo, hi);
  }

  function onKey(e) {
    const t = e.target;
    if (t && (t.tagName === 'TEXTAREA' || (t.tagName === 'INPUT' && t.type === 'text'))) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    let handled = true;
    switch (e.key) {
      case 'u': setIso(state.iso + state.step); break;
      case 'd': setIso(state.iso - state.step); break;
      case '[': state.step = state.step / 2; break;
      case ']': state.step = Math.min(state.step * 2, info.max - info.min || 1); break;
      case 'm': state.mode = MODES[(MODES.indexOf(state.mode) + 1) % MODES.length]; break;
      case 'x': case 'y': case 'z':
        state.axis = e.key;
        setSlice((sliceRange()[0] + sliceRange()[1]) / 2);
        break;
      case 'ArrowUp': case 'ArrowRight': setSlice(state.slice + 1); break;
      case 'ArrowDown': case 'ArrowLeft': setSlice(state.slice - 1); break;
      case 'PageUp': setSlice(state.slice + 10); break;
      case 'PageDown': setSlice(state.slice - 10); break;
      case 'r': resetCamera(); break;
      default: handled = false;
    }
    if (handled) {
      e.preventDefault();
      if (t && t.blur && t !== document.body) t.blur();
      changed(true);
    }
  }

  function installMouse() {
    const vp = $('viewport');
    let drag = null;
    vp.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey };
      vp.setPointerCapture(e.pointerId);
      e.preventDefault();
    });
    vp.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      if (dx === 0 && dy === 0) return;
      const size = img.clientWidth || state.size;
      if (drag.pan) {
        // Pan in units of the bounding radius; the picture follows the pointer.
        state.panx = clamp(state.panx - 2 * dx / size / state.zoom, -10, 10);
        state.pany = clamp(state.pany + 2 * dy / size / state.zoom, -10, 10);
      } else {
        state.az = clean(((state.az - dx * 0.4) % 360 + 540) % 360 - 180);
        state.el = clean(clamp(state.el + dy * 0.4, -89, 89));
      }
      changed(true);
    });
    const end = (e) => {
      if (!drag) return;
      drag = null;
      if (vp.hasPointerCapture(e.pointerId)) vp.releasePointerCapture(e.pointerId);
    };
    vp.addEventListener('pointerup', end);
    vp.addEventListener('pointercancel', end);
    vp.addEventListener('wheel', (e) => {
      e.preventDefault();
      state.zoom = clean(clamp(state.zoom * Math.exp(-e.deltaY * 0.0015), 0.01, 100));
      changed(true);
    }, { passive: false });
  }

  function installControls() {
    $('mode').addEventListener('change', (e) => { state.mode = e.target.value; changed(false); });
    $('iso').addEventListener('input', (e) => { setIso(Number(e.target.value)); changed(true); });
    $('window').addEventListener('change', (e) => { state.window = e.target.value.trim(); changed(false); });
    $('axis').addEventListener('change', (e) => {
      state.axis = e.target.value;
      setSlice((sliceRange()[0] + sliceRange()[1]) / 2);
      changed(false);
    });
    $('slice').addEventListener('input', (e) => { setSlice(Number(e.target.value)); changed(true); });
    $('proj').addEventListener('change', (e) => { state.proj = e.target.value; changed(false); });
    $('filter').addEventListener('change', (e) => { state.filter = e.target.value; changed(false); });
    $('gradient').addEventListener('change', (e) => { state.gradient = e.target.value; changed(false); });
    $('size').addEventListener('change', (e) => { state.size = Number(e.target.value); changed(false); });
    $('reset').addEventListener('click', () => { resetCamera(); changed(false); });
    $('save').addEventListener('click', saveFull);
    document.addEventListener('keydown', onKey);
  }

  async function start() {
    const res = await fetch('/api/info?' + new URLSearchParams({ token }).toString());
    if (!res.ok) { showStatus(`cannot load the volume: ${res.status}`, true); return; }
    info = await res.json();
    $('grid-name').textContent = `grid '${info.grid}' [${fmt(info.min)}, ${fmt(info.max)}]`;
    const isoInput = $('iso');
    isoInput.min = String(info.min);
    isoInput.max = String(info.max);
    state.step = niceStep(info.max - info.min || 1);
    isoInput.step = String(state.step / 10);
    state.iso = info.iso;
    state.window = info.window || '';
    // A URL hash may set the starting view: #mode=mip&iso=0.3&az=30&el=20&zoom=1.5
    const h = new URLSearchParams(location.hash.slice(1));
    if (MODES.includes(h.get('mode'))) state.mode = h.get('mode');
    for (const k of ['iso', 'az', 'el', 'zoom']) {
      const v = Number(h.get(k));
      if (h.has(k) && Number.isFinite(v)) state[k] = v;
    }
    if (h.has('iso')) setIso(state.iso);
    state.el = clamp(state.el, -89, 89);
    state.zoom = clamp(state.zoom, 0.01, 100);
    setSlice((sliceRange()[0] + sliceRange()[1]) / 2);
    installControls();
    installMouse();
    view.ready = true;
    changed(false);
  }

  start().catch((e) => showStatus(`error: ${e}`, true));
})();
