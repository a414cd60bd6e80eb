// The fixed parts of index.html (included by report_html.cpp): the style sheet, the help line,
// the detail view's frame and the script. Nothing here depends on the Report.

constexpr const char* kHelp =
    "<kbd>j</kbd>/<kbd>k</kbd> or <kbd>n</kbd>/<kbd>p</kbd> next/previous failing row · "
    "<kbd>&uarr;</kbd>/<kbd>&darr;</kbd> any row · <kbd>Enter</kbd> open · <kbd>1</kbd> side by "
    "side · <kbd>f</kbd> flip · <kbd>s</kbd> swipe · <kbd>o</kbd> onion skin · <kbd>c</kbd> class "
    "overlay · <kbd>+</kbd>/<kbd>-</kbd> zoom · <kbd>0</kbd> fit · <kbd>g</kbd>/<kbd>G</kbd> diff "
    "gain · <kbd>[</kbd>/<kbd>]</kbd> slider · <kbd>Esc</kbd> close";

constexpr const char* kCss = R"CSS(
:root{color-scheme:dark;--bg:#1a1b1e;--panel:#222327;--raise:#2a2c31;--line:#33353b;--text:#d8dade;
--dim:#8d919a;--pass:#3fb950;--fail:#f85149;--error:#e3a008;--accent:#58a6ff;--img:#262626}
*{box-sizing:border-box}
body{margin:0;background:var(--bg);color:var(--text);font:13px/1.4 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif}
.mono,pre,kbd,code{font-family:ui-monospace,"SFMono-Regular",Menlo,Consolas,"DejaVu Sans Mono",monospace;font-size:12px}
.dim{color:var(--dim)}
.t-pass{color:var(--pass)}.t-fail{color:var(--fail)}.t-error{color:var(--error)}
kbd{display:inline-block;padding:0 4px;border:1px solid var(--line);border-bottom-width:2px;border-radius:3px;background:var(--raise);color:var(--text);font-size:11px;line-height:15px}
header.top{display:flex;gap:22px;align-items:flex-start;padding:14px 18px 12px;background:var(--panel);border-bottom:1px solid var(--line)}
header h1{margin:0 0 4px;font-size:15px;font-weight:600;letter-spacing:.02em}
.overall{font-weight:800;font-size:22px;padding:8px 16px;border-radius:6px;text-transform:uppercase;letter-spacing:.08em;border:1px solid}
.overall.s-pass{color:var(--pass);background:#1c3324;border-color:#2ea043}
.overall.s-fail{color:var(--fail);background:#3a1d1f;border-color:#da3633}
.overall.s-error{color:var(--error);background:#3a2e12;border-color:#bb8009}
.counts{font-size:14px}
dl.facts{display:grid;grid-template-columns:auto 1fr;gap:2px 12px;margin:0;flex:1;font-size:12px}
dl.facts dt{color:var(--dim);text-align:right}dl.facts dd{margin:0}
p.help{margin:0;padding:5px 18px;color:var(--dim);font-size:11.5px;border-bottom:1px solid var(--line)}
h2.section{font-size:12px;text-transform:uppercase;letter-spacing:.06em;color:var(--dim);margin:18px 18px 6px}
table.rows{border-collapse:collapse;width:100%}
table.rows th{position:sticky;top:0;z-index:1;background:var(--panel);text-align:left;font-weight:600;color:var(--dim);font-size:10.5px;text-transform:uppercase;letter-spacing:.05em;padding:6px 6px;border-bottom:1px solid var(--line);white-space:nowrap}
main{overflow-x:auto}
table.rows td{padding:5px 6px;border-bottom:1px solid var(--line);vertical-align:top}
td.num{text-align:right;white-space:nowrap}
td.scene b{font-weight:600}
td.verdict{max-width:280px;min-width:170px;font-size:12px}
td.scene{min-width:110px}
tr.row{cursor:pointer}
tr.row:hover{background:#24262b}
tr.row:focus{outline:2px solid var(--accent);outline-offset:-2px;background:#25282e}
tr.s-fail>td:first-child{box-shadow:inset 3px 0 var(--fail)}
tr.s-error>td:first-child{box-shadow:inset 3px 0 var(--error)}
tr.s-pass>td:first-child{box-shadow:inset 3px 0 #2ea04380}
.badge{display:inline-block;min-width:42px;text-align:center;padding:1px 6px;border-radius:9px;font-size:10.5px;font-weight:700;text-transform:uppercase;letter-spacing:.04em}
.badge.s-pass{background:#1c3324;color:var(--pass)}.badge.s-fail{background:#3a1d1f;color:var(--fail)}.badge.s-error{background:#3a2e12;color:var(--error)}.badge.s-skip{background:var(--img);color:var(--dim)}
b.v-pass{color:var(--pass)}b.v-warn{color:var(--error)}b.v-fail{color:var(--fail)}
.msg{color:#e6b3b0;margin-top:2px;white-space:pre-wrap;word-break:break-word}
.reason{word-break:break-word}
.chip{display:inline-flex;align-items:center;gap:4px;margin:1px 3px 2px 0;padding:0 6px 0 3px;border-radius:9px;border:1px solid var(--line);background:#1d1e21;font-size:11px;white-space:nowrap;line-height:16px}
.chip i{display:inline-block;width:10px;height:10px;border-radius:2px;background:var(--c);box-shadow:0 0 0 1px #0008}
.chip b{font-weight:600;font-variant-numeric:tabular-nums}
.chip.expected{border-style:dashed;color:var(--dim)}
.chip.unexpected.fails{border-color:var(--fail);background:#2b1a1b}
.metrics{white-space:nowrap;color:#c3c6cc;line-height:1.5}
.thumbs{display:flex;gap:3px}
.thumbs img{height:45px;max-width:60px;object-fit:contain;background:var(--img);border:1px solid #000;display:block}
.noimg{display:flex;align-items:center;justify-content:center;height:45px;width:60px;background:#1f2023;border:1px dashed var(--line);color:#555a63;font-size:9px}
details.cmds summary{cursor:pointer;color:var(--accent);white-space:nowrap;font-size:12px}
details.cmds pre,.d-cmds pre{margin:4px 0;padding:6px 8px;background:#121315;border:1px solid var(--line);border-radius:4px;white-space:pre-wrap;overflow-wrap:anywhere;max-width:520px;user-select:all}
button{font:inherit;color:var(--text);background:var(--raise);border:1px solid var(--line);border-radius:4px;padding:2px 8px;cursor:pointer}
button:hover{border-color:#4a4d55}button.on{background:#1f3a5c;border-color:var(--accent)}
.detail{position:fixed;inset:0;z-index:10;display:flex;flex-direction:column;background:#151619}
.detail[hidden]{display:none}
.d-bar{display:flex;align-items:center;gap:10px;padding:8px 14px;background:var(--panel);border-bottom:1px solid var(--line)}
.d-bar h2{margin:0;font-size:15px;font-weight:600}
.spacer{flex:1}
.d-tools{display:flex;flex-wrap:wrap;align-items:center;gap:14px;padding:6px 14px;border-bottom:1px solid var(--line);background:#1c1d21}
.d-tools label{display:inline-flex;align-items:center;gap:6px;color:var(--dim)}
.d-tools output{min-width:34px;color:var(--text);font-variant-numeric:tabular-nums}
.d-tools input[type=range]{width:130px;accent-color:var(--accent)}
.d-main{display:flex;flex:1;min-height:0}
.stage{flex:1;overflow:auto;background:var(--img);padding:14px;display:flex;flex-wrap:wrap;gap:14px;align-content:flex-start;justify-content:center}
.stage figure{margin:0;display:flex;flex-direction:column;gap:4px}
.stage figcaption{color:var(--dim);font-size:11px;text-transform:uppercase;letter-spacing:.05em}
.stage .noimg.big{height:240px;width:320px}
.stage img{display:block;image-rendering:pixelated;background:#000;box-shadow:0 0 0 1px #000}
.stage.fit.side figure{flex:0 1 calc(50% - 14px)}
.stage.fit.side img{width:100%;height:auto}
.stage.fit .stack img.base{max-width:100%;max-height:calc(100vh - 190px)}
.stack{position:relative;display:inline-block;line-height:0}
.stack img.over{position:absolute;left:0;top:0;width:100%;height:100%}
.swipe-line{position:absolute;top:0;bottom:0;width:0;border-left:2px solid #fff;box-shadow:0 0 3px #000;pointer-events:none}
.corner{position:absolute;top:6px;padding:1px 6px;background:#000a;color:#fff;font-size:11px;line-height:16px;border-radius:3px;pointer-events:none}
.corner.l{left:6px}.corner.r{right:6px}
.side-panel{width:330px;overflow:auto;padding:10px 14px;border-left:1px solid var(--line);background:var(--panel);font-size:12px}
.side-panel h3{margin:12px 0 4px;font-size:10.5px;text-transform:uppercase;letter-spacing:.06em;color:var(--dim)}
.side-panel h3:first-child{margin-top:0}
.side-panel table{border-collapse:collapse}.side-panel td{padding:1px 8px 1px 0;vertical-align:top}
.side-panel td:first-child{color:var(--dim)}
.d-help{margin:0;padding:5px 14px;color:var(--dim);font-size:11.5px;border-top:1px solid var(--line);background:#1c1d21}
.noimg.big{width:320px;height:240px;font-size:12px}
)CSS";

constexpr const char* kDetailHtml = R"HTML(<div id="detail" class="detail" hidden role="dialog" aria-modal="true" aria-labelledby="d-title">
<div class="d-bar"><span id="d-status" class="badge"></span><h2 id="d-title"></h2><span id="d-sub" class="dim mono"></span><span class="spacer"></span><span id="d-pos" class="dim"></span><button id="d-prev" type="button" title="previous failing row (k)">&#9664; prev</button><button id="d-next" type="button" title="next failing row (j)">next &#9654;</button><button id="d-close" type="button" title="close (Esc)">&#10005;</button></div>
<div class="d-tools"><span id="d-modes"><button type="button" data-mode="side">side by side <kbd>1</kbd></button> <button type="button" data-mode="flip">flip <kbd>f</kbd></button> <button type="button" data-mode="swipe">swipe <kbd>s</kbd></button> <button type="button" data-mode="onion">onion <kbd>o</kbd></button> <button type="button" data-mode="classes">classes <kbd>c</kbd></button></span>
<label id="d-mix-label"><span id="d-mix-name">mix</span> <input type="range" id="d-mix" min="0" max="100" value="50"><output id="d-mix-out">50%</output></label>
<label>diff gain <input type="range" id="d-gain" min="0" max="6" step="1" value="0"><output id="d-gain-out">1&times;</output></label>
<label>zoom <button type="button" id="d-zoom-minus">&minus;</button><output id="d-zoom-out">fit</output><button type="button" id="d-zoom-plus">+</button></label></div>
<div class="d-main"><div id="d-stage" class="stage"></div><aside class="side-panel"><h3>verdict</h3><div id="d-verdict"></div><h3>classes</h3><div id="d-classes"></div><h3>metrics</h3><table id="d-metrics"></table><h3>reproduce</h3><div id="d-cmds" class="d-cmds"></div><h3>legend</h3><div id="d-legend"></div><h3>environment</h3><table id="d-env"></table></aside></div>
<p class="d-help"><kbd>1</kbd> side by side · <kbd>f</kbd> flip reference/test · <kbd>s</kbd> swipe · <kbd>o</kbd> onion skin · <kbd>c</kbd> class overlay · <kbd>[</kbd>/<kbd>]</kbd> slider · <kbd>g</kbd>/<kbd>G</kbd> diff gain · <kbd>+</kbd>/<kbd>-</kbd> zoom · <kbd>0</kbd> fit · <kbd>j</kbd>/<kbd>k</kbd> next/previous failing row · <kbd>Esc</kbd> close</p>
</div>
)HTML";

constexpr const char* kScript = R"JS(
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('report-data').textContent);
  var rows = data.rows;
  var trs = Array.prototype.slice.call(document.querySelectorAll('#rows tbody tr.row'));
  var $ = function (id) { return document.getElementById(id); };
  var ZOOMS = [0.25, 0.5, 1, 2, 3, 4, 6, 8, 12, 16];
  var view = { index: -1, mode: 'side', showTest: false, mix: 50, gain: 0, zoom: -1 };

  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) Object.keys(attrs).forEach(function (k) { e.setAttribute(k, attrs[k]); });
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }
  function clear(e) { while (e.firstChild) e.removeChild(e.firstChild); return e; }
  function gainFactor() { return Math.pow(2, view.gain); }

  function image(url, what, cls) {
    if (!url) return el('span', { 'class': 'noimg big' }, 'no ' + what);
    var img = el('img', { src: url, alt: what, 'class': cls || '' });
    img.dataset.what = what;
    if (what === 'diff') img.style.filter = 'brightness(' + gainFactor() + ') contrast(1)';
    img.addEventListener('load', function () { sizeImage(img); });
    return img;
  }
  function sizeImage(img) {
    if (img.classList.contains('over')) return;
    if (view.zoom < 0) { img.style.width = ''; return; }
    if (img.naturalWidth) img.style.width = (img.naturalWidth * ZOOMS[view.zoom]) + 'px';
  }
  function figure(url, what, caption) {
    var f = el('figure');
    f.appendChild(image(url, what));
    f.appendChild(el('figcaption', null, caption || what));
    return f;
  }
  function stack(baseUrl, baseWhat, overUrl, overWhat) {
    var s = el('div', { 'class': 'stack' });
    s.appendChild(image(baseUrl, baseWhat, 'base'));
    if (overUrl && baseUrl) s.appendChild(image(overUrl, overWhat, 'over'));
    return s;
  }

  function renderStage() {
    var row = rows[view.index], im = row.images, stage = clear($('d-stage'));
    stage.className = 'stage ' + view.mode + (view.zoom < 0 ? ' fit' : '');
    var mix = view.mix / 100, s;
    if (view.mode === 'side') {
      stage.appendChild(figure(im.reference, 'reference'));
      stage.appendChild(figure(im.test, 'test'));
      stage.appendChild(figure(im.diff, 'diff', 'diff × ' + gainFactor()));
      stage.appendChild(figure(im.classes, 'classes', 'class map'));
    } else if (view.mode === 'flip') {
      var what = view.showTest ? 'test' : 'reference';
      s = stack(view.showTest ? im.test : im.reference, what);
      s.appendChild(el('span', { 'class': 'corner l' }, what + ' — f flips'));
      s.id = 'd-flip';
      stage.appendChild(s);
    } else if (view.mode === 'swipe') {
      s = stack(im.test, 'test', im.reference, 'reference');
      var over = s.querySelector('img.over');
      if (over) over.style.clipPath = 'inset(0 ' + (100 - view.mix) + '% 0 0)';
      var line = el('div', { 'class': 'swipe-line' });
      line.style.left = view.mix + '%';
      s.appendChild(line);
      s.appendChild(el('span', { 'class': 'corner l' }, 'reference'));
      s.appendChild(el('span', { 'class': 'corner r' }, 'test'));
      s.addEventListener('mousemove', function (e) {
        var r = s.getBoundingClientRect();
        setMix(Math.round(100 * (e.clientX - r.left) / Math.max(1, r.width)));
      });
      stage.appendChild(s);
    } else if (view.mode === 'onion') {
      s = stack(im.reference, 'reference', im.test, 'test');
      setOpacity(s, mix);
      s.appendChild(el('span', { 'class': 'corner l' }, 'reference + test at ' + view.mix + '%'));
      stage.appendChild(s);
    } else {
      s = stack(im.test, 'test', im.classes, 'classes');
      setOpacity(s, mix);
      s.appendChild(el('span', { 'class': 'corner l' }, 'test + class map at ' + view.mix + '%'));
      stage.appendChild(s);
    }
    updateTools();
  }
  function setOpacity(s, mix) {
    var over = s.querySelector('img.over');
    if (over) over.style.opacity = String(mix);
  }

  function updateTools() {
    Array.prototype.forEach.call(document.querySelectorAll('#d-modes button'), function (b) {
      b.classList.toggle('on', b.dataset.mode === view.mode);
    });
    var names = { swipe: 'swipe', onion: 'test opacity', classes: 'class opacity' };
    $('d-mix-label').style.visibility = names[view.mode] ? 'visible' : 'hidden';
    $('d-mix-name').textContent = names[view.mode] || 'mix';
    $('d-mix').value = String(view.mix);
    $('d-mix-out').textContent = view.mix + '%';
    $('d-gain').value = String(view.gain);
    $('d-gain-out').textContent = gainFactor() + '×';
    $('d-zoom-out').textContent = view.zoom < 0 ? 'fit' : ZOOMS[view.zoom] + '×';
  }

  function chip(c) {
    var kind = c.expected ? 'expected' : (c.fails ? 'unexpected fails' : 'unexpected');
    var s = el('span', { 'class': 'chip ' + kind,
      title: c.name + ': ' + c.pixels + ' px, ' + (c.expected ? 'expected' : 'not expected') +
        (c.fails ? ', over its budget' : '') });
    s.style.setProperty('--c', c.colour);
    s.appendChild(el('i'));
    s.appendChild(document.createTextNode((c.expected ? '✓' : '') + c.name + ' '));
    if (c.pixels !== undefined) s.appendChild(el('b', null, c.pixels));
    return s;
  }
  function tableRows(table, pairs) {
    clear(table);
    pairs.forEach(function (p) {
      if (p[1] === '' || p[1] === null || p[1] === undefined) return;
      var tr = el('tr');
      tr.appendChild(el('td', null, p[0]));
      tr.appendChild(el('td', { 'class': 'mono' }, p[1]));
      table.appendChild(tr);
    });
  }
  function fixed(x, n) { return typeof x === 'number' ? x.toFixed(n) : ''; }

  function renderInfo() {
    var row = rows[view.index], m = row.metrics;
    $('d-status').className = 'badge s-' + row.status;
    $('d-status').textContent = row.status;
    $('d-title').textContent = row.scene;
    $('d-sub').textContent = row.sceneFile + ' · set ' + row.set + ' · ' + row.variant +
      ' · expects ' + row.expected;
    $('d-pos').textContent = (view.index + 1) + ' / ' + rows.length;
    var v = clear($('d-verdict'));
    if (row.verdict) v.appendChild(el('b', { 'class': 'v-' + row.verdict }, row.verdict + ' '));
    v.appendChild(el('span', null, row.reason));
    if (row.message) v.appendChild(el('div', { 'class': 'msg' }, row.message));
    v.appendChild(el('div', { 'class': 'dim' }, 'reference: ' + row.reference));
    var cl = clear($('d-classes'));
    row.classes.forEach(function (c) { if (c.pixels > 0 || c.expected) cl.appendChild(chip(c)); });
    if (!cl.firstChild) cl.appendChild(el('span', { 'class': 'dim' }, 'no failing pixels'));
    tableRows($('d-metrics'), [['mean', fixed(m.mean, 3)], ['max', fixed(m.max, 2) + ' at ' +
      m.maxX + ',' + m.maxY], ['RMSE', fixed(m.rmse, 3)], ['PSNR', m.psnr === null ? '∞' :
      fixed(m.psnr, 2) + ' dB'], ['p99', fixed(m.p99, 2)], ['> warn', m.overWarn + ' px'],
      ['> fail', m.overFail + ' of ' + m.pixels + ' px']]);
    var cmds = clear($('d-cmds'));
    if (row.commands.length) {
      var pre = el('pre', null, row.commands.join('\n'));
      var b = el('button', { type: 'button', 'class': 'copy' }, 'copy');
      cmds.appendChild(pre);
      cmds.appendChild(b);
    } else cmds.appendChild(el('span', { 'class': 'dim' }, 'none'));
  }
  function renderStatic() {
    var lg = $('d-legend');
    data.legend.forEach(function (c) { lg.appendChild(chip({ name: c.name, colour: c.colour })); });
    tableRows($('d-env'), Object.keys(data.environment).map(function (k) {
      return [k, data.environment[k]];
    }));
  }

  function openDetail(i) {
    if (i < 0 || i >= rows.length) return;
    view.index = i;
    view.showTest = false;
    $('detail').hidden = false;
    renderInfo();
    renderStage();
    if (trs[i]) trs[i].focus({ preventScroll: true });
    if (location.hash !== '#selftest' && history.replaceState)
      history.replaceState(null, '', '#detail=' + i);
  }
  function closeDetail() {
    $('detail').hidden = true;
    if (trs[view.index]) { trs[view.index].focus(); trs[view.index].scrollIntoView({ block: 'nearest' }); }
    if (location.hash !== '#selftest' && history.replaceState)
      history.replaceState(null, '', location.pathname + location.search);
  }
  function isOpen() { return !$('detail').hidden; }
  function setMode(mode) { view.mode = mode; renderStage(); }
  function flip() {
    if (view.mode !== 'flip') { view.showTest = false; setMode('flip'); return; }
    view.showTest = !view.showTest;
    renderStage();
  }
  function setMix(x) {
    view.mix = Math.max(0, Math.min(100, x));
    var s = document.querySelector('#d-stage .stack'), over = s && s.querySelector('img.over');
    if (view.mode === 'swipe' && over) {
      over.style.clipPath = 'inset(0 ' + (100 - view.mix) + '% 0 0)';
      s.querySelector('.swipe-line').style.left = view.mix + '%';
      updateTools();
    } else renderStage();
  }
  function setGain(g) { view.gain = Math.max(0, Math.min(6, g)); renderStage(); }
  function setZoom(z) {
    view.zoom = Math.max(-1, Math.min(ZOOMS.length - 1, z));
    renderStage();
  }
  function zoomStep(d) {
    if (view.zoom < 0) setZoom(d > 0 ? 2 : 1);
    else if (view.zoom + d < 0) setZoom(-1);
    else setZoom(view.zoom + d);
  }

  function current() {
    if (isOpen()) return view.index;
    var i = trs.indexOf(document.activeElement);
    return i >= 0 ? i : (view.index >= 0 ? view.index : -1);
  }
  function step(d, failingOnly) {
    var n = rows.length, i = current();
    for (var k = 1; k <= n; ++k) {
      var j = i < 0 ? (d > 0 ? k - 1 : n - k) : ((i + d * k) % n + n) % n;
      if (!failingOnly || (rows[j].status !== 'pass' && rows[j].status !== 'skip')) return go(j);
    }
  }
  function go(j) {
    if (isOpen()) openDetail(j);
    else { view.index = j; trs[j].focus(); trs[j].scrollIntoView({ block: 'nearest' }); }
  }

  function copyFrom(button) {
    var pre = button.parentNode.querySelector('pre');
    var text = pre.textContent;
    var done = function () { button.textContent = 'copied'; setTimeout(function () { button.textContent = 'copy'; }, 1200); };
    if (navigator.clipboard && navigator.clipboard.writeText)
      navigator.clipboard.writeText(text).then(done, function () { selectCopy(pre, done); });
    else selectCopy(pre, done);
  }
  function selectCopy(pre, done) {
    var range = document.createRange();
    range.selectNodeContents(pre);
    var sel = window.getSelection();
    sel.removeAllRanges();
    sel.addRange(range);
    try { document.execCommand('copy'); done(); } catch (e) { /* left selected to copy by hand */ }
  }

  document.addEventListener('click', function (e) {
    var t = e.target;
    if (t.closest('button.copy')) { copyFrom(t.closest('button.copy')); return; }
    if (t.closest('details.cmds')) return;
    var tr = t.closest('tr.row');
    if (tr) openDetail(Number(tr.dataset.index));
  });
  $('d-close').addEventListener('click', closeDetail);
  $('d-prev').addEventListener('click', function () { step(-1, true); });
  $('d-next').addEventListener('click', function () { step(1, true); });
  $('d-zoom-minus').addEventListener('click', function () { zoomStep(-1); });
  $('d-zoom-plus').addEventListener('click', function () { zoomStep(1); });
  $('d-mix').addEventListener('input', function (e) { setMix(Number(e.target.value)); });
  $('d-gain').addEventListener('input', function (e) { setGain(Number(e.target.value)); });
  Array.prototype.forEach.call(document.querySelectorAll('#d-modes button'), function (b) {
    b.addEventListener('click', function () { if (b.dataset.mode === 'flip') flip(); else setMode(b.dataset.mode); });
  });

  var detailKeys = {
    'Escape': closeDetail, '1': function () { setMode('side'); }, 'f': flip,
    's': function () { setMode('swipe'); }, 'o': function () { setMode('onion'); },
    'c': function () { setMode('classes'); }, '+': function () { zoomStep(1); },
    '=': function () { zoomStep(1); }, '-': function () { zoomStep(-1); },
    '0': function () { setZoom(-1); }, 'g': function () { setGain(view.gain + 1); },
    'G': function () { setGain(view.gain - 1); }, '[': function () { setMix(view.mix - 10); },
    ']': function () { setMix(view.mix + 10); }
  };
  var listKeys = {
    'j': function () { step(1, true); }, 'n': function () { step(1, true); },
    'k': function () { step(-1, true); }, 'p': function () { step(-1, true); },
    'ArrowDown': function () { if (!isOpen()) step(1, false); },
    'ArrowUp': function () { if (!isOpen()) step(-1, false); },
    'Enter': function () { if (!isOpen()) openDetail(current()); }
  };
  document.addEventListener('keydown', function (e) {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.target.tagName === 'INPUT' && e.key !== 'Escape') return;
    var f = (isOpen() && detailKeys[e.key]) || listKeys[e.key];
    if (!f) return;
    e.preventDefault();
    f();
  });

  function selftest() {
    var out = ['rows=' + trs.length + '/' + rows.length];
    if (!rows.length) return out.concat(['detail=none']);
    openDetail(0);
    var ok = isOpen() && $('d-title').textContent === rows[0].scene;
    out.push('detail=' + (ok ? 'ok' : 'fail'));
    var shown = function () { var i = document.querySelector('#d-flip img'); return i && i.getAttribute('src'); };
    var withImages = rows.findIndex(function (r) { return r.images.reference && r.images.test; });
    if (withImages < 0) out.push('flip=none');
    else {
      openDetail(withImages);
      var im = rows[withImages].images;
      flip();
      var a = shown();
      flip();
      var b = shown();
      flip();
      var c = shown();
      out.push('flip=' + (a === im.reference && b === im.test && c === im.reference ? 'ok' : 'fail'));
    }
    setMode('swipe');
    out.push('swipe=' + (document.querySelector('#d-stage .swipe-line') ? 'ok' : 'fail'));
    setMode('side');
    out.push('side=' + document.querySelectorAll('#d-stage figure').length);
    return out;
  }

  renderStatic();
  var hash = location.hash;
  if (hash === '#selftest') {
    var pre = el('pre', { id: 'selftest' }, selftest().join(' '));
    document.body.appendChild(pre);
  } else {
    var m = /^#detail=(\d+)$/.exec(hash);
    if (m) openDetail(Number(m[1]));
  }
})();
)JS";
