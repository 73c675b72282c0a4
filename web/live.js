// beamsense live view: receives the shape frames of every blade from /events (Server-Sent
// Events, see docs/live-view.md) and draws, per blade, v, w and phi along the span and
// their time histories at every point (stations and the tip), truth dashed. Vanilla JS,
// canvas 2D; no library.
'use strict';
(() => {
  const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2',
                   '#bcbd22', '#3f51b5', '#009688', '#795548'];
  const TIP_COLOUR = '#000000';
  const TRUTH_COLOUR = '#c2185b';
  const SHAPE_COLOUR = '#1d3557';
  const QUANTITIES = [
    { key: 'v', title: 'chordwise v', symbol: 'v', unit: 'm' },
    { key: 'w', title: 'flapwise w', symbol: 'w', unit: 'm' },
    { key: 'phi', title: 'twist \u03c6', symbol: '\u03c6', unit: 'rad' },
  ];
  const MAX_HISTORY_S = 60;
  const FONT = '"DejaVu Sans", "Helvetica Neue", Arial, sans-serif';

  const el = (id) => document.getElementById(id);
  let blades = [];            // per blade: { meta, frames, latest, canvases, info, truthSeen, rate }
  let rotor = null;           // serve --rotor: { meta, frames, start, latest, disc, plane, tips, info }
  let metaText = '';
  let totalFrames = 0;
  const receipts = [];        // performance.now() of recent messages, for frames/s
  let windowSeconds = Number(el('window').value);
  let paused = false;
  let dirty = false;

  // ---- formatting ----------------------------------------------------------------
  const SUPERSCRIPT = { '-': '\u207b', 0: '\u2070', 1: '\u00b9', 2: '\u00b2', 3: '\u00b3', 4: '\u2074',
                        5: '\u2075', 6: '\u2076', 7: '\u2077', 8: '\u2078', 9: '\u2079' };
  const superscript = (n) => String(n).split('').map((c) => SUPERSCRIPT[c] || c).join('');
  function formatCount(n) { return n.toLocaleString('en-US'); }
  function formatRate(r) { return r >= 100 ? Math.round(r).toLocaleString('en-US') : r.toFixed(1); }
  function trimNumber(x, decimals) {
    let s = x.toFixed(Math.max(0, decimals));
    if (s.indexOf('.') >= 0) s = s.replace(/0+$/, '').replace(/\.$/, '');
    return s === '-0' ? '0' : s;
  }

  // ---- axes ---------------------------------------------------------------------
  function niceStep(span, count) {
    const raw = span / Math.max(1, count);
    const base = Math.pow(10, Math.floor(Math.log10(raw)));
    const f = raw / base;
    return base * (f >= 7.5 ? 10 : f >= 3.5 ? 5 : f >= 1.5 ? 2 : 1);
  }
  function niceRange(lo, hi, count) {
    if (!isFinite(lo) || !isFinite(hi)) { lo = -1e-3; hi = 1e-3; }
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(lo), Math.abs(hi))) {
      const pad = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1e-6;
      lo -= pad; hi += pad;
    }
    const step = niceStep(hi - lo, count);
    return { lo: Math.floor(lo / step - 1e-9) * step, hi: Math.ceil(hi / step + 1e-9) * step, step };
  }
  function ticks(lo, hi, step) {
    const out = [];
    for (let k = Math.ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; ++k) out.push(k * step);
    return out;
  }
  // Engineering scaling so that tick labels stay short: 0.0012 m is shown as 1.2 with "×10⁻³".
  function axisScale(lo, hi) {
    const m = Math.max(Math.abs(lo), Math.abs(hi));
    if (!(m > 0) || (m >= 1e-2 && m < 1e4)) return 0;
    return 3 * Math.floor(Math.log10(m) / 3);
  }

  // ---- canvas plot --------------------------------------------------------------
  // Sizes the canvas to its CSS box at the device pixel ratio and clears it.
  function clearCanvas(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    const ctx = canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    return { ctx, w, h };
  }

  // spec: { title, xlabel, symbol, unit, x: {lo, hi}, y: {lo, hi, step}, series: [{ xs, ys, colour,
  //         dashed, width, markers: [{ x, y, colour, tip }] }] }
  function drawPlot(canvas, spec) {
    const { ctx, w, h } = clearCanvas(canvas);
    const left = 62, right = 12, top = 24, bottom = 42;
    const pw = w - left - right, ph = h - top - bottom;
    if (pw < 20 || ph < 20) return 0;
    const X = (x) => left + (x - spec.x.lo) / (spec.x.hi - spec.x.lo) * pw;
    const Y = (y) => top + (1 - (y - spec.y.lo) / (spec.y.hi - spec.y.lo)) * ph;

    // frame, grid, ticks
    ctx.font = `12px ${FONT}`;
    ctx.fillStyle = '#1d232b';
    ctx.strokeStyle = '#e3e7ec';
    ctx.lineWidth = 1;
    const xstep = niceStep(spec.x.hi - spec.x.lo, Math.max(3, Math.floor(pw / 80)));
    const xt = ticks(spec.x.lo, spec.x.hi, xstep);
    const yt = ticks(spec.y.lo, spec.y.hi, spec.y.step);
    const xdec = -Math.floor(Math.log10(xstep) + 1e-9);
    const yexp = axisScale(spec.y.lo, spec.y.hi);
    const yscale = Math.pow(10, -yexp);
    const ydec = -Math.floor(Math.log10(spec.y.step * yscale) + 1e-9);
    ctx.beginPath();
    for (const x of xt) { ctx.moveTo(Math.round(X(x)) + 0.5, top); ctx.lineTo(Math.round(X(x)) + 0.5, top + ph); }
    for (const y of yt) { ctx.moveTo(left, Math.round(Y(y)) + 0.5); ctx.lineTo(left + pw, Math.round(Y(y)) + 0.5); }
    ctx.stroke();
    if (spec.y.lo < 0 && spec.y.hi > 0) {  // zero line
      ctx.strokeStyle = '#aab3bf';
      ctx.beginPath();
      ctx.moveTo(left, Math.round(Y(0)) + 0.5);
      ctx.lineTo(left + pw, Math.round(Y(0)) + 0.5);
      ctx.stroke();
    }
    ctx.strokeStyle = '#8a94a1';
    ctx.strokeRect(left + 0.5, top + 0.5, pw - 1, ph - 1);
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    for (const x of xt) ctx.fillText(trimNumber(x, xdec), X(x), top + ph + 4);
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    for (const y of yt) ctx.fillText(trimNumber(y * yscale, ydec), left - 5, Y(y));
    // labels
    ctx.font = `13px ${FONT}`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'bottom';
    ctx.fillText(spec.xlabel, left + pw / 2, h - 3);
    ctx.save();
    ctx.translate(14, top + ph / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textBaseline = 'middle';
    const unit = yexp ? `\u00d710${superscript(yexp)} ${spec.unit}` : spec.unit;
    ctx.fillText(`${spec.symbol} [${unit}]`, 0, 0);
    ctx.restore();
    ctx.font = `bold 13px ${FONT}`;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    ctx.fillText(spec.title, left, 5);

    // series, clipped to the plot area
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, pw, ph);
    ctx.clip();
    let drawn = 0;
    for (const s of spec.series) {
      ctx.strokeStyle = s.colour;
      ctx.lineWidth = s.width || 1.6;
      ctx.setLineDash(s.dashed ? [6, 4] : []);
      ctx.beginPath();
      let pen = false, segments = 0, run = 0;
      for (let i = 0; i < s.xs.length; ++i) {
        const y = s.ys[i];
        if (y === null || !isFinite(y)) { pen = false; continue; }   // a flagged frame: gap
        if (pen) { ctx.lineTo(X(s.xs[i]), Y(y)); if (++run === 1) ++segments; } else { ctx.moveTo(X(s.xs[i]), Y(y)); run = 0; }
        pen = true;
      }
      ctx.stroke();
      if (segments > 0) ++drawn;
      ctx.setLineDash([]);
      for (const m of s.markers || []) {
        if (m.y === null || !isFinite(m.y)) continue;
        const px = X(m.x), py = Y(m.y);
        ctx.fillStyle = m.colour;
        ctx.strokeStyle = '#ffffff';
        ctx.lineWidth = 1.2;
        ctx.beginPath();
        if (m.tip) { ctx.moveTo(px, py - 6); ctx.lineTo(px + 6, py); ctx.lineTo(px, py + 6); ctx.lineTo(px - 6, py); ctx.closePath(); }
        else ctx.arc(px, py, 4.5, 0, 2 * Math.PI);
        ctx.fill();
        ctx.stroke();
      }
    }
    ctx.restore();
    canvas.dataset.series = String(drawn);
    canvas.dataset.draws = String(Number(canvas.dataset.draws || 0) + 1);
    return drawn;
  }

  // ---- page structure -------------------------------------------------------------
  function pointLabel(meta, i) {
    const x = meta.points[i];
    if (i < meta.stations) return `station ${i + 1}`;
    if (Math.abs(x - meta.length) <= 1e-9 * Math.max(1, meta.length)) return 'tip';
    return `point ${i + 1}`;
  }
  function pointColour(meta, i) {
    if (i >= meta.stations && Math.abs(meta.points[i] - meta.length) <= 1e-9 * Math.max(1, meta.length)) return TIP_COLOUR;
    return PALETTE[i % PALETTE.length];
  }
  // A panel: <section class=cls id=id><h2>title<span class=info>info</span></h2><div class=plots>
  function panel(cls, id, title, infoText) {
    const section = document.createElement('section');
    section.className = cls;
    section.id = id;
    const h2 = document.createElement('h2');
    h2.textContent = title;
    const info = document.createElement('span');
    info.className = 'info';
    info.textContent = infoText;
    h2.appendChild(info);
    section.appendChild(h2);
    const grid = document.createElement('div');
    grid.className = 'plots';
    return { section, info, grid };
  }
  function buildBlades(meta) {
    const main = el('blades');
    main.textContent = '';
    blades = meta.blades.map((m, b) => {
      const { section, info, grid } = panel('blade', `blade-${b}`, m.name, 'no frame yet');
      const canvases = { span: {}, history: {} };
      for (const kind of ['span', 'history']) {
        for (const q of QUANTITIES) {
          const c = document.createElement('canvas');
          c.className = `plot ${kind} ${q.key}`;
          c.dataset.series = '0';
          c.dataset.draws = '0';
          canvases[kind][q.key] = c;
          grid.appendChild(c);
        }
      }
      section.appendChild(grid);
      const legend = document.createElement('div');
      legend.className = 'legend';
      section.appendChild(legend);
      main.appendChild(section);
      const blade = { meta: m, frames: [], start: 0, latest: null, canvases, info, legend, truthSeen: false,
                      rate: [] };
      buildLegend(blade);
      return blade;
    });
    rotor = meta.rotor ? buildRotor(meta.rotor, meta.blades) : null;
  }

  // ---- the rotor panel (serve --rotor) ---------------------------------------------
  // The disc seen from above, nose up, turning anticlockwise: psi = 0 aft (down), 90 deg on
  // the advancing side (right). Each blade is drawn at its azimuth psi_k = psi_1 + 2 pi k / N,
  // its tip dot coloured by the sign of its tip flap w (red up, blue down), its size by |w|.
  function buildRotor(meta, bladeMetas) {
    const { section, info, grid } = panel('blade rotor', 'rotor', `rotor (${meta.blades} blades)`, 'no rotor frame yet');
    const canvas = (cls) => { const c = document.createElement('canvas'); c.className = `plot ${cls}`; c.dataset.series = '0'; c.dataset.draws = '0'; grid.appendChild(c); return c; };
    const disc = canvas('disc'), plane = canvas('tpp'), tips = canvas('tips');
    section.appendChild(grid);
    const legend = document.createElement('div');
    legend.className = 'legend';
    const names = bladeMetas.slice(0, meta.blades).map((b) => b.name);
    names.forEach((n, k) => {
      const s = document.createElement('span');
      s.className = 'key';
      s.innerHTML = `<span class="swatch" style="border-color:${PALETTE[k % PALETTE.length]}"></span>`;
      s.appendChild(document.createTextNode(`${n}: tip w`));  // a blade name is the user's text
      legend.appendChild(s);
    });
    [['coning \u03b2\u2080', PLANE_COLOURS[0]], ['longitudinal \u03b2\u2081c', PLANE_COLOURS[1]], ['lateral \u03b2\u2081s', PLANE_COLOURS[2]]].forEach(([n, c]) => {
      const s = document.createElement('span');
      s.className = 'key';
      s.innerHTML = `<span class="swatch" style="border-color:${c}"></span>${n}`;
      legend.appendChild(s);
    });
    section.appendChild(legend);
    const main = el('blades');
    main.insertBefore(section, main.firstChild);
    return { meta, names, frames: [], start: 0, latest: null, disc, plane, tips, info };
  }
  const PLANE_COLOURS = ['#1d3557', '#d62728', '#2ca02c'];
  const DEG = 180 / Math.PI;

  function drawDisc(canvas, r) {
    const { ctx, w, h } = clearCanvas(canvas);
    const f = r.latest;
    const n = r.meta.blades;
    const R = r.meta.hub_radius + r.meta.blade_length;
    const cx = w / 2, cy = h / 2 + 8, scale = (Math.min(w, h - 40) / 2 - 18) / Math.max(R, 1e-9);
    ctx.font = `bold 13px ${FONT}`;
    ctx.fillStyle = '#1d232b';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    ctx.fillText('rotor disc from above, tip flap w', 6, 5);
    ctx.strokeStyle = '#aab3bf';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.arc(cx, cy, R * scale, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.font = `12px ${FONT}`;
    ctx.fillStyle = '#47505c';
    ctx.textAlign = 'center';
    ctx.fillText('nose', cx, cy - R * scale - 16);
    ctx.textBaseline = 'bottom';
    ctx.fillText('tail, \u03c8 = 0', cx, cy + R * scale + 16);
    ctx.save();
    ctx.translate(cx + R * scale + 12, cy);
    ctx.rotate(Math.PI / 2);
    ctx.textBaseline = 'middle';
    ctx.fillText('advancing, \u03c8 = 90\u00b0', 0, 0);
    ctx.restore();
    ctx.textBaseline = 'middle';
    if (!f) return 0;
    let wmax = 0;
    for (const x of f.tip_w) if (x !== null && Number.isFinite(x)) wmax = Math.max(wmax, Math.abs(x));
    for (let k = 0; k < n; ++k) {
      const psi = f.azimuth + 2 * Math.PI * k / n;
      const ux = Math.sin(psi), uy = Math.cos(psi);  // canvas y grows downwards: psi = 0 is down
      const r0 = r.meta.hub_radius * scale, r1 = R * scale;
      ctx.strokeStyle = PALETTE[k % PALETTE.length];
      ctx.lineWidth = 3;
      ctx.beginPath();
      ctx.moveTo(cx + ux * r0, cy + uy * r0);
      ctx.lineTo(cx + ux * r1, cy + uy * r1);
      ctx.stroke();
      const tw = f.tip_w[k];
      const size = 4 + (wmax > 0 && Number.isFinite(tw) ? 6 * Math.abs(tw) / wmax : 0);
      ctx.fillStyle = !Number.isFinite(tw) ? '#8a94a1' : tw > 0 ? '#c62828' : '#1565c0';  // grey: no value
      ctx.beginPath();
      ctx.arc(cx + ux * r1, cy + uy * r1, size, 0, 2 * Math.PI);
      ctx.fill();
      // the blade's number beside its tip, inside the disc; the values are listed top left
      ctx.fillStyle = '#1d232b';
      ctx.textAlign = 'center';
      ctx.fillText(String(k + 1), cx + ux * (r1 - 16) + uy * 10, cy + uy * (r1 - 16) - ux * 10);
      ctx.textAlign = 'left';
      ctx.fillText(`${k + 1} ${r.names[k]}: ${Number.isFinite(tw) ? (tw * 1e3).toFixed(1) : '\u2013'} mm`, 6, 26 + 15 * k);
    }
    ctx.fillStyle = '#1d232b';
    ctx.beginPath();
    ctx.arc(cx, cy, 3, 0, 2 * Math.PI);
    ctx.fill();
    canvas.dataset.series = String(n);
    canvas.dataset.draws = String(Number(canvas.dataset.draws || 0) + 1);
    return n;
  }

  function onRotor(msg) {
    if (!rotor) return;
    if (rotor.latest && msg.t < rotor.latest.t - 1e-9) { rotor.frames = []; rotor.start = 0; }
    rotor.frames.push(msg);
    rotor.latest = msg;
    while (rotor.start < rotor.frames.length && rotor.frames[rotor.start].t < msg.t - MAX_HISTORY_S) ++rotor.start;
    if (rotor.start > 1024) { rotor.frames = rotor.frames.slice(rotor.start); rotor.start = 0; }
    dirty = true;
  }

  function renderRotor() {
    const r = rotor;
    if (!r || !r.latest) return;
    const f = r.latest;
    const deg = (x) => (x === null || !Number.isFinite(x) ? '\u2013' : `${(x * DEG).toFixed(3)}\u00b0`);
    const psi = (((f.azimuth * DEG) % 360) + 360) % 360;
    r.info.textContent = `t = ${f.t.toFixed(3)} s \u00b7 \u03c8\u2081 = ${psi.toFixed(1)}\u00b0 \u00b7 ` +
      `tip-path plane: coning ${deg(f.coning)}, longitudinal ${deg(f.longitudinal)}, lateral ${deg(f.lateral)}`;
    drawDisc(r.disc, r);
    const t1 = f.t, t0 = t1 - windowSeconds;
    let first = r.start;
    while (first < r.frames.length && r.frames[first].t < t0) ++first;
    const frames = r.frames.slice(first);
    const times = frames.map((x) => x.t);
    const range = (series) => {
      let lo = Infinity, hi = -Infinity;
      for (const s of series) for (const y of s.ys) if (y !== null && Number.isFinite(y)) { if (y < lo) lo = y; if (y > hi) hi = y; }
      return niceRange(lo, hi, 5);
    };
    const plane = ['coning', 'longitudinal', 'lateral'].map((key, i) => ({
      xs: times, ys: frames.map((x) => (x[key] === null ? null : x[key] * DEG)), colour: PLANE_COLOURS[i], width: 1.8 }));
    drawPlot(r.plane, { title: `tip-path plane, last ${windowSeconds} s`, xlabel: 'time t [s]', symbol: '\u03b2', unit: 'deg',
                        x: { lo: t0, hi: t1 > t0 ? t1 : t0 + 1 }, y: range(plane), series: plane });
    const tips = r.names.map((n, k) => ({ xs: times, ys: frames.map((x) => x.tip_w[k]), colour: PALETTE[k % PALETTE.length], width: 1.6 }));
    drawPlot(r.tips, { title: `tip flap w of each blade, last ${windowSeconds} s`, xlabel: 'time t [s]', symbol: 'w', unit: 'm',
                       x: { lo: t0, hi: t1 > t0 ? t1 : t0 + 1 }, y: range(tips), series: tips });
  }
  function buildLegend(blade) {
    const m = blade.meta;
    blade.legend.textContent = '';
    const add = (html) => { const s = document.createElement('span'); s.className = 'key'; s.innerHTML = html; blade.legend.appendChild(s); };
    m.points.forEach((x, i) => {
      const tip = pointColour(m, i) === TIP_COLOUR;
      add(`<span class="marker${tip ? ' tip' : ''}" style="background:${pointColour(m, i)}"></span>` +
          `${pointLabel(m, i)} (x = ${trimNumber(x, 3)} m)`);
    });
    add(`<span class="swatch" style="border-color:${SHAPE_COLOUR}"></span>reconstructed`);
    if (blade.truthSeen) add(`<span class="swatch dashed" style="border-color:${TRUTH_COLOUR}"></span>truth (dashed)`);
  }

  // ---- data ---------------------------------------------------------------------
  function onFrame(msg) {
    const blade = blades[msg.blade];
    if (!blade) return;
    const now = performance.now();
    ++totalFrames;
    receipts.push(now);
    if (blade.latest && msg.t < blade.latest.t - 1e-9) { blade.frames = []; blade.start = 0; }  // time restarted
    blade.frames.push(msg);
    blade.latest = msg;
    blade.rate.push([now, msg.seq]);
    while (blade.rate.length > 2 && now - blade.rate[0][0] > 2000) blade.rate.shift();
    if (msg.truth && !blade.truthSeen) { blade.truthSeen = true; buildLegend(blade); }
    // drop frames older than the longest history window
    while (blade.start < blade.frames.length && blade.frames[blade.start].t < msg.t - MAX_HISTORY_S) ++blade.start;
    if (blade.start > 1024) { blade.frames = blade.frames.slice(blade.start); blade.start = 0; }
    dirty = true;
  }

  function updateCounters() {
    const now = performance.now();
    while (receipts.length && now - receipts[0] > 2000) receipts.shift();
    el('frames').textContent = formatCount(totalFrames);
    document.body.dataset.frames = String(totalFrames);
    if (receipts.length > 1) el('fps').textContent = formatRate((receipts.length - 1) / ((receipts[receipts.length - 1] - receipts[0]) / 1000));
    let source = 0, known = false;
    for (const b of blades) {
      if (b.rate.length > 1) {
        const [t0, s0] = b.rate[0], [t1, s1] = b.rate[b.rate.length - 1];
        if (t1 > t0) { source += (s1 - s0) / ((t1 - t0) / 1000); known = true; }
      }
    }
    if (known) el('source-fps').textContent = formatRate(source);
  }

  function render() {
    renderRotor();
    for (const blade of blades) {
      const m = blade.meta;
      const latest = blade.latest;
      if (!latest) continue;
      blade.info.textContent = `t = ${latest.t.toFixed(3)} s \u00b7 frame ${formatCount(latest.seq)}`;
      const t1 = latest.t, t0 = t1 - windowSeconds;
      let first = blade.start;
      while (first < blade.frames.length && blade.frames[first].t < t0) ++first;
      const frames = blade.frames.slice(first);
      const times = frames.map((f) => f.t);
      const order = m.points.map((x, i) => i).sort((a, b) => m.points[a] - m.points[b]);
      const xs = order.map((i) => m.points[i]);
      const xmax = Math.max(m.length, ...m.points) * 1.025;  // room for the tip marker
      for (const q of QUANTITIES) {
        // one y range for the span plot and the history of the same quantity
        let lo = Infinity, hi = -Infinity;
        for (const f of frames) {
          for (const arr of [f[q.key], f.truth ? f.truth[q.key] : null]) {
            if (!arr) continue;
            for (const y of arr) if (y !== null && isFinite(y)) { if (y < lo) lo = y; if (y > hi) hi = y; }
          }
        }
        const canvasH = blade.canvases.span[q.key].clientHeight || 300;
        const y = niceRange(lo, hi, Math.max(3, Math.floor(canvasH / 50)));
        const span = [];
        if (latest.truth) span.push({ xs, ys: order.map((i) => latest.truth[q.key][i]), colour: TRUTH_COLOUR, dashed: true, width: 1.8 });
        span.push({
          xs, ys: order.map((i) => latest[q.key][i]), colour: SHAPE_COLOUR, width: 2,
          markers: order.map((i) => ({ x: m.points[i], y: latest[q.key][i], colour: pointColour(m, i),
                                        tip: pointColour(m, i) === TIP_COLOUR })),
        });
        drawPlot(blade.canvases.span[q.key], {
          title: `${q.title} along the span`, xlabel: 'span x [m]', symbol: q.symbol, unit: q.unit,
          x: { lo: 0, hi: xmax }, y, series: span,
        });
        const history = [];
        m.points.forEach((x, i) => {
          const colour = pointColour(m, i);
          if (blade.truthSeen) history.push({ xs: times, ys: frames.map((f) => (f.truth ? f.truth[q.key][i] : null)), colour, dashed: true, width: 1.3 });
          history.push({ xs: times, ys: frames.map((f) => f[q.key][i]), colour, width: 1.6 });
        });
        drawPlot(blade.canvases.history[q.key], {
          title: `${q.title}, last ${windowSeconds} s`, xlabel: 'time t [s]', symbol: q.symbol, unit: q.unit,
          x: { lo: t0, hi: t1 > t0 ? t1 : t0 + 1 }, y, series: history,
        });
      }
    }
  }

  // Drawn from a timer rather than requestAnimationFrame: the frames arrive at ~30 Hz, and
  // rAF does not run in a headless browser without a compositor frame (the browser test).
  function tick() {
    updateCounters();
    if (dirty && !paused) { dirty = false; render(); }
  }

  // ---- /stats -------------------------------------------------------------------
  function flatten(obj, prefix, out) {
    for (const [k, v] of Object.entries(obj || {})) {
      const key = prefix ? `${prefix}.${k}` : k;
      if (v !== null && typeof v === 'object' && !Array.isArray(v)) flatten(v, key, out);
      else out[key] = v;
    }
    return out;
  }
  // Prefers the documented top-level keys; otherwise sums (counts) or maxes (latency) every
  // leaf with that name, e.g. per-blade statistics.
  function pick(flat, names, combine) {
    for (const n of names) if (typeof flat[n] === 'number') return { value: flat[n], key: n };
    let value = null, key = null;
    for (const [k, v] of Object.entries(flat)) {
      const last = k.split('.').pop();
      if (typeof v === 'number' && names.some((n) => n.split('.').pop() === last && (n.indexOf('.') < 0 || k.indexOf(n.split('.')[0]) >= 0))) {
        value = value === null ? v : combine(value, v);
        key = k;
      }
    }
    return value === null ? null : { value, key };
  }
  function latencyText(found) {
    if (!found) return '\u2013';
    const k = found.key.toLowerCase();
    const unit = /(_|\b)ns\b|_ns/.test(k) ? 'ns' : /(_|\b)ms\b|_ms/.test(k) ? 'ms' : /(_|\b)s\b/.test(k) && !/us/.test(k) ? 's' : '\u00b5s';
    return `${trimNumber(found.value, found.value >= 100 ? 0 : 1)} ${unit}`;
  }
  // The fault monitor's left-out channels, per blade, marked in red ('none' when monitored
  // and healthy, a dash when no blade runs a monitor).
  function showFaults(stats) {
    const out = el('faults');
    const monitored = (stats.blades || []).filter((b) => b.faults);
    out.replaceChildren();
    if (!monitored.length) { out.textContent = '\u2013'; return; }
    const failed = [];
    for (const b of monitored)
      for (const name of b.faults.excluded || []) failed.push(monitored.length > 1 ? `${b.name}: ${name}` : name);
    if (!failed.length) { out.textContent = 'none'; out.className = ''; return; }
    for (const text of failed) {
      const span = document.createElement('span');
      span.className = 'failed-channel';
      span.textContent = text;
      out.appendChild(span);
    }
    out.className = 'has-failed';
  }
  async function pollStats() {
    try {
      const response = await fetch('stats', { cache: 'no-store' });
      const stats = await response.json();
      el('stats-json').textContent = JSON.stringify(stats, null, 2);
      const flat = flatten(stats, '', {});
      const sum = (a, b) => a + b;
      const drops = pick(flat, ['drops', 'dropped', 'frames_dropped'], sum);
      const bad = pick(flat, ['bad_frames', 'bad', 'malformed'], sum);
      const p99 = pick(flat, ['latency_us.p99', 'latency.p99', 'latency_ns.p99', 'p99_us', 'p99'], Math.max);
      el('drops').textContent = drops ? formatCount(drops.value) : '\u2013';
      el('bad-frames').textContent = bad ? formatCount(bad.value) : '\u2013';
      el('latency-p99').textContent = latencyText(p99);
      showFaults(stats);
    } catch (e) {
      el('stats-json').textContent = `/stats: ${e}`;
    }
  }

  // ---- wiring -------------------------------------------------------------------
  function setStatus(text, cls) { const s = el('status'); s.textContent = text; s.className = `status ${cls}`; }
  // The stream is opened once the page has loaded, so that the never-ending response does
  // not hold up the load event (and a headless browser waiting for it).
  function connect() {
    const events = new EventSource('events');
    events.addEventListener('open', () => setStatus('connected', 'connected'));
    events.addEventListener('error', () => {
      const closed = events.readyState === EventSource.CLOSED;
      setStatus(closed ? 'closed' : 'reconnecting', closed ? 'closed' : 'connecting');
    });
    events.addEventListener('meta', (e) => {
      if (e.data !== metaText) { metaText = e.data; buildBlades(JSON.parse(e.data)); }
    });
    events.addEventListener('message', (e) => onFrame(JSON.parse(e.data)));
    events.addEventListener('rotor', (e) => onRotor(JSON.parse(e.data)));
  }
  el('window').addEventListener('change', (e) => { windowSeconds = Number(e.target.value); dirty = true; });
  el('pause').addEventListener('click', (e) => {
    paused = !paused;
    e.target.textContent = paused ? 'resume' : 'pause';
    dirty = true;
  });
  window.addEventListener('resize', () => { dirty = true; });
  if (document.readyState === 'complete') connect(); else window.addEventListener('load', () => setTimeout(connect, 0));
  pollStats();
  setInterval(pollStats, 1000);
  setInterval(tick, 33);
})();
