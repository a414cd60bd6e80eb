// The report page's script (validate/report/index.html). It draws the whole page from the report
// in #report-data, which is report.json's own text (docs/report.md), and sets every string from
// it as text or as an attribute, never as markup. It needs no network and works from file://.
(function() {
'use strict';

const $ = (id) => document.getElementById(id);
const report = JSON.parse($('report-data').textContent);
const rows = report.rows;
const colours = {};
(report.legend || []).forEach((c) => {
    colours[c.name] = c.colour;
});

// ---- helpers -----------------------------------------------------------------------------

function el(tag, attrs, text) {
    const e = document.createElement(tag);
    if (attrs)
        Object.keys(attrs).forEach((k) => {
            if (attrs[k] !== null) e.setAttribute(k, attrs[k]);
        });
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
}
function clear(e) {
    while (e.firstChild) e.removeChild(e.firstChild);
    return e;
}
function plural(n, one, many) { return n + ' ' + (n === 1 ? one : (many || one + 's')); }
function fixed(x, n) { return typeof x === 'number' ? x.toFixed(n) : '–'; }
/// A relative path as a URL: each segment percent-encoded.
function url(path) { return path ? path.split('/').map(encodeURIComponent).join('/') : ''; }
function seconds(s) {
    if (s < 60) return s.toFixed(2) + ' s';
    const m = Math.floor(s / 60);
    return m + ' min ' + String(Math.round(s - 60 * m)).padStart(2, '0') + ' s';
}

/// What a row is, for the list, the filter and j/k: "fail", "error", "caught" (a pass whose
/// comparison failed as the scene expects: a breakage caught), "pass" or "skip" (`--missing
/// skip`: the engine rendered no image for it).
function kind(row) {
    if (row.status !== 'pass') return row.status;
    return row.verdict && row.verdict !== 'pass' && row.expected !== 'pass' ? 'caught' : 'pass';
}
const KIND_ORDER = {
    fail: 0,
    error: 1,
    caught: 2,
    pass: 3,
    skip: 4
};
const KIND_WORDS = {
    fail: 'failed',
    error: 'errored',
    caught: 'caught as expected',
    pass: 'passed',
    skip: 'skipped'
};
/// The rows in the order the list shows them: failed, errored, caught as expected, passed;
/// report order within each. j/k follow the first three groups in this order.
const order =
    rows.map((r, i) => i)
        .sort((a, b) => (KIND_ORDER[kind(rows[a])] - KIND_ORDER[kind(rows[b])]) || (a - b));
const worth = (i) => kind(rows[i]) !== 'pass' && kind(rows[i]) !== 'skip';

function chip(c) {
    const kindClass = c.expected ? 'expected' : (c.fails ? 'unexpected fails' : 'unexpected');
    const title = c.pixels === undefined ? c.name :
                                           c.name + ': ' + plural(c.pixels, 'pixel') + ', ' +
            (c.expected ? 'expected' : 'not expected') + (c.fails ? ', over its budget' : '');
    const s = el('span', {'class': 'chip ' + kindClass, title: title});
    s.style.setProperty('--c', colours[c.name] || '#888888');
    s.appendChild(el('i'));
    s.appendChild(document.createTextNode((c.expected ? '✓' : '') + c.name + ' '));
    if (c.pixels !== undefined) s.appendChild(el('b', null, c.pixels));
    return s;
}
/// The classes worth a chip: those with pixels, and the expected ones (found or missing).
const shownClasses = (row) => row.classes.filter((c) => c.pixels > 0 || c.expected);

function verdictNodes(row, into) {
    const k = kind(row);
    if (k === 'error') {
        into.appendChild(el('b', {'class': 'v-error'}, 'error: the row could not be run'));
    } else if (k === 'caught') {
        into.appendChild(el('b', {'class': 'v-caught'}, 'caught as expected'));
        into.appendChild(el('span', {'class': 'dim'}, ' (compare says ' + row.verdict + ') '));
    } else if (row.verdict) {
        into.appendChild(el('b', {'class': 'v-' + row.verdict}, row.verdict + ' '));
    }
    if (row.reason) into.appendChild(el('span', {'class': 'reason'}, row.reason));
    if (row.message) into.appendChild(el('div', {'class': 'msg'}, row.message));
}
function subtitle(row) {
    const parts = [row.sceneFile, 'set ' + row.set];
    if (row.variant && row.variant !== '-') parts.push(row.variant);
    if (row.expected) parts.push('expects ' + row.expected);
    return parts.join(' · ');
}
function commandNodes(commands) {
    const box = el('div');
    commands.forEach((command) => {
        const line = el('div', {'class': 'cmd mono'});
        command.split(' ').forEach((word, i) => {
            if (i) line.appendChild(document.createTextNode(' '));
            line.appendChild(el('span', {'class': word.charAt(0) === '-' ? 'flag' : null}, word));
        });
        box.appendChild(line);
    });
    box.appendChild(
        el('p', {'class': 'note'},
           'Run them from this report\'s folder, with stencilref on ' +
               'PATH; they write over this row\'s files in the folder.'));
    const copy = el('button', {type: 'button', 'class': 'copy'}, 'copy');
    copy.dataset.text = commands.join('\n');
    box.appendChild(copy);
    return box;
}

// ---- the header, the list and the goldens ------------------------------------------------

const counts = {
    fail: 0,
    error: 0,
    caught: 0,
    pass: 0,
    skip: 0
};
rows.forEach((r) => {
    counts[kind(r)] += 1;
});

function renderHeader() {
    document.title =
        'stencilref validate: ' + report.status + ' (' + plural(rows.length, 'row') + ')';
    const overall = $('overall');
    overall.className = 'overall s-' + report.status;
    overall.textContent = report.status;
    const c = clear($('counts'));
    c.appendChild(document.createTextNode(plural(rows.length, 'row') + ': '));
    ['fail', 'error', 'caught', 'pass', 'skip'].forEach((k) => {
        if (k === 'skip' && counts.skip === 0) return;
        const b =
            el('button', {type: 'button', 'class': 't-' + k, title: 'show only these rows'},
               counts[k] + ' ' + (k === 'caught' ? 'caught as expected' : k));
        b.dataset.kind = k;
        b.addEventListener('click', () => {
            setFilter('status', filter.status === k ? '' : k);
        });
        c.appendChild(b);
    });
    const s = report.settings, facts = clear($('facts'));
    const fact = (dt, dd) => {
        facts.appendChild(el('dt', null, dt));
        facts.appendChild(el('dd', null, dd));
    };
    fact(
        'settings',
        'stencilref ' + s.toolVersion + ' · spp ' + s.spp + ' · ' +
            (s.testMode ? '--test: the user\'s images' : 'rasterizer variants') +
            (s.shard ? ' · shard ' + s.shard : '') + ' · ' + plural(s.scenes.length, 'scene file'));
    fact(
        'time',
        seconds(report.totalSeconds) + ' wall · ' + seconds(report.cpuSeconds) + ' CPU' +
            (report.slowestScene ?
                 ' · slowest ' + report.slowestScene + ' ' + seconds(report.slowestSeconds) :
                 ''));
    fact('goldens', goldensText());
    const e = report.environment;
    fact(
        'environment',
        [
            ['CPU', e.cpu], ['ISA', e.isa], ['Embree', e.embreeVersion], ['Mesa', e.mesaVersion],
            ['LLVM', e.llvmVersion], ['GL', e.glRenderer], ['OpenImageIO', e.openImageIOVersion]
        ].filter((p) => p[1])
                .map((p) => p[0] + ' ' + p[1])
                .join(' · ') ||
            'unknown');
}
function goldensText() {
    const g = report.goldens;
    if (!g.length) return report.goldensUpdated ? 'updated' : 'not checked';
    const exact = g.filter((x) => x.exact).length;
    const failing = g.filter((x) => x.status !== 'pass').length;
    const whys = Array.from(new Set(g.filter((x) => !x.exact && x.why).map((x) => x.why)));
    return g.length + ' checked: ' + exact + ' exact, ' + (g.length - exact) + ' tolerant' +
        (whys.length ? ' (' + whys.join('; ') + ')' : '') +
        (failing ? ' · ' + failing + ' not as stored' : ' · all pass') +
        (report.goldensUpdated ? ' · updated' : '');
}

function thumb(row, what) {
    const im = row.images, full = im[what], small = (im.thumbnails || {})[what];
    if (!full) return el('span', {'class': 'noimg t-' + what, title: 'no ' + what}, what);
    const img = el('img', {
        src: url(small || full),
        alt: what,
        title: what,
        loading: 'lazy',
        decoding: 'async',
        'class': 't-' + what
    });
    return img;
}
const trs = [];
function rowElement(i) {
    const row = rows[i], k = kind(row), m = row.metrics;
    const tr = el('div', {
        role: 'row',
        'class': 'row s-' + row.status + (k === 'caught' ? ' caught' : ''),
        tabindex: '0',
        id: 'row-' + i
    });
    tr.dataset.i = String(i);
    const status = el('div', {role: 'cell'});
    status.appendChild(el('span', {'class': 'badge s-' + row.status}, row.status));
    if (k === 'caught') status.appendChild(el('span', {'class': 'sub'}, 'caught'));
    tr.appendChild(status);
    const scene = el('div', {role: 'cell', 'class': 'scene'});
    scene.appendChild(el('b', null, row.scene));
    scene.appendChild(el('div', {'class': 'dim mono'}, row.sceneFile));
    scene.appendChild(
        el('div', {'class': 'dim'},
           'set ' + row.set + (row.variant && row.variant !== '-' ? ' · ' + row.variant : '') +
               ' · ' + row.reference));
    tr.appendChild(scene);
    tr.appendChild(el('div', {role: 'cell', 'class': 'mono c-exp'}, row.expected));
    const verdict = el('div', {role: 'cell', 'class': 'verdict'});
    verdictNodes(row, verdict);
    tr.appendChild(verdict);
    const cls = el('div', {role: 'cell', 'class': 'classes'});
    shownClasses(row).forEach((c) => cls.appendChild(chip(c)));
    tr.appendChild(cls);
    const metrics = el('div', {role: 'cell', 'class': 'c-metrics'});
    if (k !== 'error' || row.verdict) {
        const d = el('div', {'class': 'metrics mono'});
        d.appendChild(
            el('span', {title: 'mean error (1/255)'}, 'mean ' + fixed(m.meanError, 2) + ' '));
        d.appendChild(
            el('span', {title: 'max error (1/255) at pixel ' + m.maxX + ',' + m.maxY},
               'max ' + fixed(m.maxError, 0)));
        d.appendChild(el('br'));
        d.appendChild(
            el('span', {title: 'PSNR'}, (m.psnr === null ? '∞' : fixed(m.psnr, 1) + ' dB') + ' '));
        d.appendChild(
            el('span', {title: 'pixels over the fail threshold'}, m.pixelsOverFail + ' >fail'));
        metrics.appendChild(d);
    } else
        metrics.appendChild(el('span', {'class': 'dim'}, '–'));
    tr.appendChild(metrics);
    const thumbs = el('div', {role: 'cell', 'class': 'c-thumbs'});
    const t = el('div', {'class': 'thumbs'});
    if (row.images.reference || row.images.test) {
        ['reference', 'test', 'diff', 'classes'].forEach((w) => t.appendChild(thumb(row, w)));
    } else
        t.appendChild(el('span', {'class': 'dim'}, 'no images'));
    thumbs.appendChild(t);
    tr.appendChild(thumbs);
    const cmds = el('div', {role: 'cell', 'class': 'c-cmds'});
    if (row.commands.length) {
        const d = el('details', {'class': 'cmds'});
        d.appendChild(el('summary', null, plural(row.commands.length, 'cmd')));
        d.appendChild(commandNodes(row.commands));
        cmds.appendChild(d);
    }
    tr.appendChild(cmds);
    tr.appendChild(el('div', {role: 'cell', 'class': 'num mono c-s'}, fixed(row.seconds, 2)));
    return tr;
}
/// Row i's element, made the first time it is drawn.
function rowNode(i) {
    if (!trs[i]) trs[i] = rowElement(i);
    return trs[i];
}

// ---- the list: only the rows near the window are in the document ---------------------------
// A report of 1000 rows would otherwise lay out every row on a filter and paint rows as they
// scroll in. The rows the filter shows are `shownRows` (in list order); those within a window's
// height of the visible part are in #rows-body, and its top and bottom padding stand for the
// rest at their measured heights (the mean measured height for rows not yet drawn). A row drawn
// for the first time at another height than estimated moves the rows below it only: scroll
// anchoring keeps the rows in view still. Ctrl+F finds only drawn rows; the filter finds all.

const heights = new Float64Array(rows.length);  // border-box heights; 0: not measured yet
let measured = {count: 0, sum: 0};
let shownRows = order.slice();
let tops = new Float64Array(1);  // tops[k]: shownRows[k]'s top in the list body; tops[n]: total
let drawn = {first: -1, last: -1};
let drawPending = false;

function heightOf(i) { return heights[i] || (measured.count ? measured.sum / measured.count : 84); }
function computeTops() {
    tops = new Float64Array(shownRows.length + 1);
    for (let k = 0; k < shownRows.length; ++k) tops[k + 1] = tops[k] + heightOf(shownRows[k]);
}
function setPadding() {
    const body = $('rows-body'), n = shownRows.length;
    body.style.paddingTop = (drawn.last < 0 ? 0 : tops[drawn.first]) + 'px';
    body.style.paddingBottom = (drawn.last < 0 ? 0 : tops[n] - tops[drawn.last]) + 'px';
}
/// Puts the rows within a window's height of the visible part into the list body (one layout
/// read, then writes only).
function drawWindow() {
    drawPending = false;
    const body = $('rows-body'), n = shownRows.length;
    const y = -body.getBoundingClientRect().top, h = window.innerHeight;
    // Nothing changes while the drawn rows reach half a window beyond the visible part (so that
    // most scrolled frames only scroll); else the rows from 1.5 windows above it to 2.5 below.
    if (drawn.last >= 0 && (drawn.first === 0 || tops[drawn.first] <= y - h / 2) &&
        (drawn.last === n || tops[drawn.last] >= y + 1.5 * h))
        return;
    let lo = 0, hi = n;  // the first row whose bottom is below y - 1.5 h
    while (lo < hi) {
        const mid = (lo + hi) >> 1;
        if (tops[mid + 1] > y - 1.5 * h)
            hi = mid;
        else
            lo = mid + 1;
    }
    let last = lo;
    while (last < n && tops[last] < y + 2.5 * h) ++last;
    if (lo === drawn.first && last === drawn.last) return;
    const want = shownRows.slice(lo, last).map(rowNode);
    const keep = new Set(want);
    Array.from(body.children).forEach((c) => {
        if (keep.has(c)) return;
        sizes.unobserve(c);
        body.removeChild(c);
    });
    let at = body.firstChild;
    want.forEach((tr, k) => {
        tr.setAttribute('aria-rowindex', String(lo + k + 2));
        if (at === tr) {
            at = at.nextSibling;
            return;
        }
        body.insertBefore(tr, at);
        sizes.observe(tr);
    });
    drawn = {first: lo, last: last};
    setPadding();
}
function scheduleDraw() {
    if (drawPending) return;
    drawPending = true;
    requestAnimationFrame(drawWindow);
}
/// Drawn rows report their heights once laid out; the paddings follow.
const sizes = new ResizeObserver((entries) => {
    let changed = false;
    entries.forEach((e) => {
        const i = Number(e.target.dataset.i);
        const box = e.borderBoxSize && e.borderBoxSize[0];
        const h = box ? box.blockSize : e.target.offsetHeight;
        if (!h || h === heights[i]) return;
        if (heights[i]) {
            measured.sum -= heights[i];
        } else
            measured.count += 1;
        measured.sum += h;
        heights[i] = h;
        changed = true;
    });
    if (!changed) return;
    computeTops();
    setPadding();
    scheduleDraw();
});
/// Draws row i (scrolling the window to it when it is out of view) and focuses it.
function revealRow(i) {
    const k = shownRows.indexOf(i);
    if (k < 0) return;
    const top = $('rows-body').getBoundingClientRect().top + tops[k];
    const head = document.querySelector('#rows .rhead').getBoundingClientRect().height;
    if (top < head)
        window.scrollBy(0, top - head);
    else if (top + heightOf(i) > window.innerHeight)
        window.scrollBy(0, top + heightOf(i) - window.innerHeight);
    drawWindow();
    trs[i].focus({preventScroll: true});
}
window.addEventListener('scroll', scheduleDraw, {passive: true});

function renderList() {
    $('rows').setAttribute('aria-rowcount', String(rows.length + 1));
    computeTops();
    const g = clear($('goldens'));
    if (!report.goldens.length) return;
    g.appendChild(el('h2', {'class': 'section'}, 'goldens'));
    const table = el('table', {'class': 'rows goldens'});
    const head = el('tr');
    ['status', 'scene', 'set', 'check', 'message'].forEach(
        (h) => head.appendChild(el('th', null, h)));
    table.appendChild(el('thead')).appendChild(head);
    const tb = table.appendChild(el('tbody'));
    report.goldens.forEach((x) => {
        const tr = el('tr');
        tr.appendChild(el('td')).appendChild(
            el('span', {'class': 'badge s-' + x.status}, x.status));
        tr.appendChild(el('td')).appendChild(el('b', null, x.scene));
        tr.appendChild(el('td', {'class': 'mono'}, x.set));
        tr.appendChild(el('td', null, x.exact ? 'exact' : 'tolerant ' + (x.why || '')));
        tr.appendChild(el('td', {'class': 'msg'}, x.message || ''));
        tb.appendChild(tr);
    });
    g.appendChild(table);
}

// ---- the filter --------------------------------------------------------------------------

const filter = {
    status: '',
    verdict: '',
    variant: '',
    cls: '',
    text: ''
};
const FILTER_INPUTS = {
    status: 'f-status',
    verdict: 'f-verdict',
    variant: 'f-variant',
    cls: 'f-class',
    text: 'f-text'
};
function fillSelect(id, values) {
    const s = $(id);
    Array.from(new Set(values))
        .filter((v) => v)
        .sort()
        .forEach((v) => s.appendChild(el('option', {value: v}, v)));
}
/// What the filter compares in a row, worked out once per row.
function filterKey(row) {
    return {
        kind: kind(row),
        verdict: row.verdict || 'none',
        variant: row.variant,
        classes: row.classes.filter((c) => c.pixels > 0).map((c) => c.name),
        text: row.scene.toLowerCase() + '\n' + row.sceneFile.toLowerCase()
    };
}
const filterKeys = rows.map(filterKey);
function matches(i, text) {
    const key = filterKeys[i];
    if (filter.status && key.kind !== filter.status) return false;
    if (filter.verdict && key.verdict !== filter.verdict) return false;
    if (filter.variant && key.variant !== filter.variant) return false;
    if (filter.cls && key.classes.indexOf(filter.cls) < 0) return false;
    return !text || key.text.indexOf(text) >= 0;
}
function applyFilter() {
    const text = filter.text.toLowerCase().replace(/\n/g, ' ');
    shownRows = order.filter((i) => matches(i, text));
    const shown = shownRows.length;
    $('rows').setAttribute('aria-rowcount', String(shown + 1));
    computeTops();
    drawn = {first: -1, last: -1};
    drawWindow();
    $('f-shown').textContent = shown === rows.length ?
        plural(rows.length, 'row') :
        shown + ' of ' + plural(rows.length, 'row') + ' shown';
    const none = $('no-rows');
    none.hidden = shown > 0;
    none.textContent = rows.length ? 'No row matches the filter.' : 'The report has no rows.';
    Array.prototype.forEach.call(document.querySelectorAll('#counts button'), (b) => {
        b.classList.toggle('on', b.dataset.kind === filter.status);
    });
    renderHelp();
}
function setFilter(key, value) {
    filter[key] = value;
    $(FILTER_INPUTS[key]).value = value;
    applyFilter();
}
function initFilter() {
    fillSelect('f-verdict', rows.map((r) => r.verdict || 'none'));
    fillSelect('f-variant', rows.map((r) => r.variant));
    fillSelect(
        'f-class',
        [].concat.apply(
            [], rows.map((r) => r.classes.filter((c) => c.pixels > 0).map((c) => c.name))));
    Object.keys(FILTER_INPUTS).forEach((key) => {
        const input = $(FILTER_INPUTS[key]);
        input.addEventListener(key === 'text' ? 'input' : 'change', () => {
            filter[key] = input.value.trim();
            applyFilter();
        });
    });
    $('f-clear').addEventListener('click', () => {
        Object.keys(filter).forEach((k) => {
            filter[k] = '';
            $(FILTER_INPUTS[k]).value = '';
        });
        applyFilter();
    });
    $('filters').addEventListener('submit', (e) => e.preventDefault());
}

// ---- the detail view ---------------------------------------------------------------------

const LEVELS = [0.125, 0.25, 0.5, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64];
const MIN_MARK = 12;  // px: a failing region is marked at least this large, whatever the zoom
const view = {
    i: -1,
    mode: 'side',
    showTest: false,
    mix: 50,
    gain: 0,
    boxes: true,
    loupe: false,
    scale: 0,
    fit: 1,
    fitting: true,
    tx: 0,
    ty: 0,
    vw: 0,
    vh: 0,
    w: 0,
    h: 0,
    region: -1,
    flicker: 0,
    pointer: null,
    panes: [],
};
let pushed = false;  // the open detail view has a history entry of its own (Back closes it)

function isOpen() { return !$('detail').hidden; }
function gainFactor() { return Math.pow(2, view.gain); }
function regions(row) { return row.classes.filter((c) => c.box && c.pixels > 0); }

/// The images of a mode: each pane is a list of layers drawn in the same place.
function panesOf(mode, im) {
    switch (mode) {
        case 'side':
            return [
                [['reference', im.reference]], [['test', im.test]], [['diff', im.diff]],
                [['classes', im.classes]]
            ];
        case 'flip':
        case 'flicker':
            return [[['reference', im.reference], ['test', im.test]]];
        case 'swipe':
            return [[['test', im.test], ['reference', im.reference]]];
        case 'onion':
            return [[['reference', im.reference], ['test', im.test]]];
        default:
            return [[['test', im.test], ['classes', im.classes]]];
    }
}
function caption(what) {
    const im = rows[view.i].images;
    if (what !== 'diff') return what === 'classes' ? 'class map' : what;
    const scale = im.diffScale || 1, g = gainFactor();
    return 'diff |Δ| × ' + (scale * g) + (g > 1 ? ' (map × ' + scale + ', gain × ' + g + ')' : '');
}

function buildStage() {
    const row = rows[view.i], im = row.images, stage = clear($('d-stage'));
    stage.className = 'stage ' + view.mode;
    view.panes = panesOf(view.mode, im).map((layers) => {
        const fig = el('figure', {'class': 'pane'});
        const cap = el('figcaption');
        const box = el('div', {'class': 'view'});
        const imgs = layers.map((layer) => {
            if (!layer[1]) return null;
            const img = el('img', {alt: layer[0], draggable: 'false'});
            img.dataset.what = layer[0];
            if (layer[0] === 'diff') img.style.filter = 'brightness(' + gainFactor() + ')';
            img.addEventListener('load', () => {
                if (!view.w && img.naturalWidth) {
                    view.w = img.naturalWidth;
                    view.h = img.naturalHeight;
                    layout();
                }
            });
            showImage(
                img, layer[1], (im.previews || {})[layer[0]], (im.thumbnails || {})[layer[0]]);
            return img;
        });
        let clip = null;
        imgs.forEach((img, k) => {
            if (!img) return;
            if (view.mode === 'swipe' && k === 1) {
                clip = el('div', {'class': 'clip'});
                clip.style.cssText = 'position:absolute;left:0;top:0;bottom:0;overflow:hidden';
                clip.appendChild(img);
                box.appendChild(clip);
            } else
                box.appendChild(img);
        });
        if (!imgs.some((x) => x))
            box.appendChild(
                el('span', {'class': 'noimg'}, 'no ' + layers.map((l) => l[0]).join(' or ')));
        const marks = el('div', {'class': 'marks'});
        box.appendChild(marks);
        if (view.mode === 'swipe') {
            box.appendChild(el('div', {'class': 'swipe-line'}));
            box.appendChild(el('span', {'class': 'corner l'}, 'reference'));
            box.appendChild(el('span', {'class': 'corner r'}, 'test'));
        }
        fig.appendChild(cap);
        fig.appendChild(box);
        stage.appendChild(fig);
        attachPointer(box);
        return {fig: fig, cap: cap, box: box, imgs: imgs, layers: layers, clip: clip, marks: marks};
    });
    layout();
    if (view.mode === 'flicker')
        startFlicker();
    else
        stopFlicker();
    updateLayers();
    updateTools();
}

/// Shows a row image in `img`: its preview when it has one (a 4K image at fit needs no more),
/// else the full image; the thumbnail (decoded for the list already), scaled up, is the
/// background until then, so that the view opens without waiting for a decode. `data-ready` is
/// set once the source shown is decoded, `data-full` once that is the full image.
function showImage(img, full, preview, small) {
    img.dataset.fullSrc = url(full);
    if (preview) img.dataset.previewSrc = url(preview);
    if (small) img.style.backgroundImage = 'url("' + url(small) + '")';
    img.decoding = 'async';
    setSource(img, preview ? img.dataset.previewSrc : img.dataset.fullSrc);
}
function setSource(img, src) {
    img.dataset.ready = '';
    img.dataset.full = '';
    img.addEventListener('load', () => {
        img.style.backgroundImage = '';
        img.dataset.ready = '1';
        if (src === img.dataset.fullSrc) img.dataset.full = '1';
    }, {once: true});
    img.src = src;
}
/// Zoomed past the preview's own pixels, an image switches to the full one (the preview stays
/// as the background until it is decoded).
function sharpen(img, shownWidth) {
    if (!img.dataset.previewSrc || img.dataset.full ||
        img.getAttribute('src') === img.dataset.fullSrc)
        return;
    if (!img.naturalWidth || shownWidth <= img.naturalWidth) return;
    img.style.backgroundImage = 'url("' + img.dataset.previewSrc + '")';
    setSource(img, img.dataset.fullSrc);
}
/// Lets the browser drop the decoded pixels of a row's images once its view is left.
function releaseImages() {
    Array.prototype.forEach.call(
        document.querySelectorAll('#d-stage img'), (img) => img.removeAttribute('src'));
}

/// Sizes the panes for the stage and the scale. At fit, the scale is the largest that shows
/// every pane whole (an integer from 1× up, so pixels stay square and even); the side-by-side
/// panes go in the grid (4 × 1, 2 × 2, 1 × 4) that allows the largest.
function layout() {
    const stage = $('d-stage'), row = rows[view.i];
    // The image point at the panes' centre, kept when zoomed (the image's centre at fit).
    const keep = !view.fitting && view.scale > 0 && view.vw > 0;
    const cx0 = keep ? (view.vw / 2 - view.tx) / view.scale : 0,
          cy0 = keep ? (view.vh / 2 - view.ty) / view.scale : 0;
    if (!view.w) {
        view.w = row.images.width || 0;
        view.h = row.images.height || 0;
    }
    const w = view.w || 640, h = view.h || 480, n = view.panes.length;
    const W = stage.clientWidth - 16, H = stage.clientHeight - 16, gap = 8, capH = 18;
    let best = {s: 0, cols: 1, rows: 1};
    const grids = n === 4 ? [[4, 1], [2, 2], [1, 4]] : [[1, 1]];
    grids.forEach((g) => {
        const cw = (W - gap * (g[0] - 1)) / g[0], ch = (H - gap * (g[1] - 1)) / g[1] - capH;
        const s = Math.min(cw / w, ch / h);
        if (s > best.s) best = {s: s, cols: g[0], rows: g[1], cw: cw, ch: ch};
    });
    view.fit = best.s >= 1 ? Math.floor(best.s) : best.s;
    view.cellW = Math.floor(best.cw);
    view.cellH = Math.floor(best.ch);
    stage.style.gridTemplateColumns = 'repeat(' + best.cols + ', auto)';
    if (view.fitting || !view.scale) view.scale = view.fit;
    sizePanes();
    centreOn(keep ? cx0 : w / 2, keep ? cy0 : h / 2);
}
function sizePanes() {
    const w = view.w || 640, h = view.h || 480;
    // The panes keep their fit size at every zoom, so that the point under the cursor stays put.
    view.vw = Math.max(16, Math.min(view.cellW, Math.round(w * view.fit)));
    view.vh = Math.max(16, Math.min(view.cellH, Math.round(h * view.fit)));
    view.panes.forEach((p) => {
        p.box.style.width = view.vw + 'px';
        p.box.style.height = view.vh + 'px';
        p.fig.style.width = view.vw + 'px';
    });
}
/// Keeps the image over its pane: smaller than the pane, it is centred; larger, any of its
/// edges can reach the pane's edge and no further.
function clampAxis(t, image, pane) {
    if (image <= pane) return (pane - image) / 2;
    return Math.min(0, Math.max(pane - image, t));
}
function centreOn(u, v) {
    view.tx = view.vw / 2 - u * view.scale;
    view.ty = view.vh / 2 - v * view.scale;
    applyTransform();
}
function applyTransform() {
    const w = view.w || 640, h = view.h || 480, s = view.scale;
    view.tx = clampAxis(view.tx, w * s, view.vw);
    view.ty = clampAxis(view.ty, h * s, view.vh);
    view.panes.forEach((p) => {
        p.imgs.forEach((img) => {
            if (!img) return;
            img.style.left = view.tx + 'px';
            img.style.top = view.ty + 'px';
            img.style.width = (w * s) + 'px';
            img.style.height = (h * s) + 'px';
            img.classList.toggle('smooth', s < 1);
            sharpen(img, w * s * (window.devicePixelRatio || 1));
        });
        if (p.clip) p.clip.style.width = view.mix + '%';
        const line = p.box.querySelector('.swipe-line');
        if (line) line.style.left = view.mix + '%';
        drawMarks(p);
    });
    $('d-zoom-out').textContent = view.fitting ? 'fit ' + shortScale(s) : shortScale(s);
}
function shortScale(s) { return (s >= 1 ? String(s) : s.toFixed(2).replace(/0+$/, '')) + '×'; }
function drawMarks(p) {
    const marks = clear(p.marks), row = rows[view.i], s = view.scale;
    const put = (x0, y0, x1, y1, colour, cls, title) => {
        let left = view.tx + x0 * s, top = view.ty + y0 * s;
        let width = (x1 - x0 + 1) * s, height = (y1 - y0 + 1) * s;
        if (width < MIN_MARK) {
            left -= (MIN_MARK - width) / 2;
            width = MIN_MARK;
        }
        if (height < MIN_MARK) {
            top -= (MIN_MARK - height) / 2;
            height = MIN_MARK;
        }
        const m = el('div', {'class': 'mark ' + cls, title: title});
        m.style.cssText = 'left:' + (left - 2) + 'px;top:' + (top - 2) + 'px;width:' + (width + 4) +
            'px;height:' + (height + 4) + 'px';
        m.style.setProperty('--c', colour);
        marks.appendChild(m);
    };
    if (view.boxes) {
        // The classes that matter to the verdict: expected, or failing it (not tolerated edges).
        regions(row)
            .filter((c) => c.expected || c.fails)
            .forEach(
                (c) =>
                    put(c.box.x0, c.box.y0, c.box.x1, c.box.y1, colours[c.name] || '#888', 'region',
                        c.name));
    }
    if (view.worst)
        put(row.metrics.maxX, row.metrics.maxY, row.metrics.maxX, row.metrics.maxY, '#fff', 'worst',
            'worst pixel');
}

/// Zooms one level in (d > 0) or out, keeping the image point under (px, py) of a pane, or
/// the pane's centre, in place. Out past the fit scale is fit.
function zoomStep(d, px, py) {
    if (px === undefined) {
        px = view.vw / 2;
        py = view.vh / 2;
    }
    const s = view.scale;
    let next = d > 0 ? LEVELS.find((l) => l > s + 1e-9) :
                       LEVELS.slice().reverse().find((l) => l < s - 1e-9);
    if (next === undefined) next = d > 0 ? LEVELS[LEVELS.length - 1] : view.fit;
    view.fitting = d < 0 && next <= view.fit;
    if (view.fitting) next = view.fit;
    const u = (px - view.tx) / s, v = (py - view.ty) / s;
    view.scale = next;
    view.tx = px - u * next;
    view.ty = py - v * next;
    applyTransform();
}
function fit() {
    view.fitting = true;
    view.scale = view.fit;
    sizePanes();
    centreOn((view.w || 640) / 2, (view.h || 480) / 2);
}
function zoomTo(s, u, v) {
    view.fitting = false;
    view.scale = s;
    sizePanes();
    centreOn(u, v);
}
function worstPixel() {
    const m = rows[view.i].metrics;
    view.worst = true;
    zoomTo(Math.max(8, view.scale), m.maxX + 0.5, m.maxY + 0.5);
    $('d-where').textContent =
        'worst pixel ' + m.maxX + ',' + m.maxY + ' (max ' + fixed(m.maxError, 1) + ')';
}
function nextRegion(d) {
    const list = regions(rows[view.i]);
    if (!list.length) {
        $('d-where').textContent = 'no failing region';
        return;
    }
    view.region = ((view.region + d) % list.length + list.length) % list.length;
    const c = list[view.region], b = c.box;
    const bw = b.x1 - b.x0 + 1, bh = b.y1 - b.y0 + 1;
    const s =
        Math.max(1, Math.min(16, Math.floor(0.8 * Math.min(view.cellW / bw, view.cellH / bh))));
    zoomTo(s, (b.x0 + b.x1 + 1) / 2, (b.y0 + b.y1 + 1) / 2);
    $('d-where').textContent = c.name + ' ' + (view.region + 1) + '/' + list.length + ': ' + b.x0 +
        ',' + b.y0 + '–' + b.x1 + ',' + b.y1;
}

function updateLayers() {
    view.panes.forEach((p) => {
        p.imgs.forEach((img, k) => {
            if (!img) return;
            const what = p.layers[k][0];
            if (view.mode === 'flip' || view.mode === 'flicker')
                img.style.visibility = (what === 'test') === view.showTest ? 'visible' : 'hidden';
            else if ((view.mode === 'onion' || view.mode === 'classes') && k === 1)
                img.style.opacity = String(view.mix / 100);
            if (what === 'diff') img.style.filter = 'brightness(' + gainFactor() + ')';
        });
        const names = p.layers.map((l) => l[0]);
        let text = names.length === 1 ? caption(names[0]) : '';
        if (view.mode === 'flip') text = (view.showTest ? 'test' : 'reference') + ' · f flips';
        if (view.mode === 'flicker')
            text = (view.showTest ? 'test' : 'reference') + ' · flicker every 0.5 s';
        if (view.mode === 'swipe') text = 'reference left, test right of the line';
        if (view.mode === 'onion') text = 'test over reference at ' + view.mix + '%';
        if (view.mode === 'classes') text = 'class map over test at ' + view.mix + '%';
        p.cap.textContent = text;
    });
    applyTransform();
}
function startFlicker() {
    stopFlicker();
    view.flicker = setInterval(() => {
        view.showTest = !view.showTest;
        updateLayers();
    }, 500);
}
function stopFlicker() {
    if (view.flicker) clearInterval(view.flicker);
    view.flicker = 0;
}

function updateTools() {
    Array.prototype.forEach.call(document.querySelectorAll('#d-modes button'), (b) => {
        b.classList.toggle('on', b.dataset.mode === view.mode);
    });
    const names = {swipe: 'swipe', onion: 'test opacity', classes: 'class opacity'};
    $('d-mix-label').style.visibility = names[view.mode] ? 'visible' : 'hidden';
    $('d-mix-name').textContent = names[view.mode] || 'mix';
    $('d-mix').value = String(view.mix);
    $('d-mix-out').textContent = view.mix + '%';
    $('d-gain').value = String(view.gain);
    $('d-gain-out').textContent = '×' + gainFactor();
    $('d-boxes').classList.toggle('on', view.boxes);
    $('d-loupe').classList.toggle('on', view.loupe);
    const hasRegions = regions(rows[view.i]).length > 0;
    $('d-region').disabled = !hasRegions;
}

// Pointer: drag pans, the wheel zooms at the cursor, the loupe follows it, swipe follows it.
let loupe = null;
function attachPointer(box) {
    let drag = null;
    box.addEventListener('pointerdown', (e) => {
        if (e.button !== 0) return;
        drag = {x: e.clientX, y: e.clientY, tx: view.tx, ty: view.ty, moved: false};
        try {
            box.setPointerCapture(e.pointerId);
        } catch (err) { /* a pointer gone already */
        }
        box.classList.add('dragging');
    });
    box.addEventListener('pointermove', (e) => {
        const r = box.getBoundingClientRect();
        view.pointer = {box: box, x: e.clientX - r.left, y: e.clientY - r.top};
        if (drag) {
            view.fitting = false;
            view.tx = drag.tx + e.clientX - drag.x;
            view.ty = drag.ty + e.clientY - drag.y;
            applyTransform();
        } else if (view.mode === 'swipe') {
            setMix(Math.round(100 * view.pointer.x / Math.max(1, r.width)));
        }
        showWhere();
        drawLoupe(e);
    });
    const end = () => {
        drag = null;
        box.classList.remove('dragging');
    };
    box.addEventListener('pointerup', end);
    box.addEventListener('pointercancel', end);
    box.addEventListener('pointerleave', () => {
        view.pointer = null;
        hideLoupe();
    });
    box.addEventListener('wheel', (e) => {
        e.preventDefault();
        const r = box.getBoundingClientRect();
        zoomStep(e.deltaY < 0 ? 1 : -1, e.clientX - r.left, e.clientY - r.top);
    }, {passive: false});
}
function pixelAt(x, y) {
    return [Math.floor((x - view.tx) / view.scale), Math.floor((y - view.ty) / view.scale)];
}
function showWhere() {
    if (!view.pointer) return;
    const p = pixelAt(view.pointer.x, view.pointer.y);
    if (p[0] >= 0 && p[1] >= 0 && p[0] < view.w && p[1] < view.h)
        $('d-where').textContent = 'pixel ' + p[0] + ',' + p[1];
}
function drawLoupe(e) {
    if (!view.loupe || !view.pointer) {
        hideLoupe();
        return;
    }
    const pane = view.panes.find((p) => p.box === view.pointer.box);
    const img = pane && pane.imgs.filter((x) => x && x.style.visibility !== 'hidden').pop();
    if (!img || !img.complete || !img.naturalWidth) return;
    if (!loupe) {
        loupe = el('canvas', {'class': 'loupe', width: '192', height: '192'});
        document.body.appendChild(loupe);
    }
    const p = pixelAt(view.pointer.x, view.pointer.y), n = 16, k = 192 / n;
    const ctx = loupe.getContext('2d');
    ctx.imageSmoothingEnabled = false;
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, 192, 192);
    const k2 = img.naturalWidth / (view.w || img.naturalWidth);  // a preview's pixels per pixel
    ctx.drawImage(img, (p[0] - n / 2) * k2, (p[1] - n / 2) * k2, n * k2, n * k2, 0, 0, 192, 192);
    ctx.strokeStyle = '#58a6ff';
    ctx.strokeRect(k * n / 2, k * n / 2, k, k);
    loupe.style.left = Math.min(window.innerWidth - 200, e.clientX + 24) + 'px';
    loupe.style.top = Math.min(window.innerHeight - 200, e.clientY + 24) + 'px';
    loupe.hidden = false;
}
function hideLoupe() {
    if (loupe) loupe.hidden = true;
}

function renderInfo() {
    const row = rows[view.i], m = row.metrics, k = kind(row), im = row.images;
    $('d-status').className = 'badge s-' + row.status;
    $('d-status').textContent = k === 'caught' ? 'pass · caught' : row.status;
    $('d-title').textContent = row.scene;
    $('d-sub').textContent = subtitle(row);
    const seq = worthSequence();
    const at = seq.indexOf(view.i);
    $('d-pos').textContent = at >= 0 ? (at + 1) + ' of ' + seq.length + ' worth looking at' :
                                       'row ' + (order.indexOf(view.i) + 1) + ' of ' + rows.length;
    const v = clear($('d-verdict'));
    verdictNodes(row, v);
    v.appendChild(el('div', {'class': 'dim'}, 'reference: ' + row.reference));
    const cl = clear($('d-classes'));
    shownClasses(row).forEach((c) => cl.appendChild(chip(c)));
    if (!cl.firstChild)
        cl.appendChild(
            el('span', {'class': 'dim'},
               k === 'error'    ? 'none: the row could not be run' :
                   k === 'skip' ? 'none: skipped, no test image' :
                                  'no failing pixels'));
    const table = clear($('d-metrics'));
    const put = (a, b) => {
        const tr = table.appendChild(el('tr'));
        tr.appendChild(el('td', null, a));
        tr.appendChild(el('td', {'class': 'mono'}, b));
    };
    if ((k === 'error' || k === 'skip') && !row.verdict)
        put('none', 'the row could not be run');
    else {
        put('mean', fixed(m.meanError, 3));
        put('max', fixed(m.maxError, 2) + ' at ' + m.maxX + ',' + m.maxY);
        put('RMSE', fixed(m.rmse, 3));
        put('PSNR', m.psnr === null ? '∞ (identical)' : fixed(m.psnr, 2) + ' dB');
        put('p99', fixed(m.p99, 2));
        put('> warn', plural(m.pixelsOverWarn, 'pixel'));
        put('> fail', m.pixelsOverFail + ' of ' + plural(m.pixels, 'pixel'));
    }
    const ims = clear($('d-images'));
    if (im.width) ims.appendChild(el('div', null, im.width + ' × ' + im.height + ' px'));
    const links = el('div');
    [['reference PNG', im.reference], ['test PNG', im.test], ['diff map', im.diff],
     ['class map', im.classes], ['reference EXR', im.referenceExr], ['test EXR', im.testExr]]
        .forEach((l) => {
            if (!l[1]) return;
            if (links.firstChild) links.appendChild(document.createTextNode(' · '));
            links.appendChild(el('a', {href: url(l[1]), target: '_blank', rel: 'noopener'}, l[0]));
        });
    if (!links.firstChild) links.appendChild(el('span', {'class': 'dim'}, 'no images'));
    ims.appendChild(links);
    const cmds = clear($('d-cmds'));
    if (row.commands.length)
        cmds.appendChild(commandNodes(row.commands));
    else
        cmds.appendChild(el('span', {'class': 'dim'}, 'none'));
}
function renderStatic() {
    const lg = $('d-legend');
    (report.legend || []).forEach((c) => lg.appendChild(chip({name: c.name})));
    const e = report.environment, env = $('d-env');
    [['CPU', e.cpu], ['ISA', e.isa], ['Embree', e.embreeVersion], ['Mesa', e.mesaVersion],
     ['LLVM', e.llvmVersion], ['GL', e.glRenderer], ['OpenImageIO', e.openImageIOVersion],
     ['stencilref', report.settings.toolVersion]]
        .forEach((p) => {
            if (!p[1]) return;
            const tr = env.appendChild(el('tr'));
            tr.appendChild(el('td', null, p[0]));
            tr.appendChild(el('td', {'class': 'mono'}, p[1]));
        });
}

/// Shows row i's detail view (the URL's hash already says so).
function showDetail(i) {
    if (!(i >= 0 && i < rows.length)) return;
    const wasOpen = isOpen();
    if (wasOpen && view.i !== i) releaseImages();
    view.i = i;
    view.showTest = false;
    view.w = 0;
    view.h = 0;
    view.fitting = true;
    view.region = -1;
    view.worst = false;
    $('d-where').textContent = '';
    $('detail').hidden = false;
    $('page').inert = true;
    document.body.classList.add('modal');
    renderInfo();
    buildStage();
    if (!wasOpen || !$('detail').contains(document.activeElement)) $('d-close').focus();
}
function hideDetail() {
    if (!isOpen()) return;
    stopFlicker();
    hideLoupe();
    $('detail').hidden = true;
    $('page').inert = false;
    document.body.classList.remove('modal');
    releaseImages();
    clear($('d-stage'));
    view.panes = [];
    revealRow(view.i);
}
function rowFromHash() {
    const m = /^#row=(\d+)$/.exec(location.hash);
    return m ? Number(m[1]) : -1;
}
function onHash() {
    const i = rowFromHash();
    if (i >= 0 && i < rows.length)
        showDetail(i);
    else {
        pushed = false;
        hideDetail();
    }
}
/// Opens row i: a new history entry from the list (so Back closes it), the same entry when
/// moving between rows in the detail view.
function openDetail(i) {
    if (!(i >= 0 && i < rows.length)) return;
    if (isOpen()) {
        location.replace('#row=' + i);
        return;
    }
    pushed = true;
    location.hash = 'row=' + i;
}
function closeDetail() {
    if (!isOpen()) return;
    if (pushed) {
        pushed = false;
        history.back();
        return;
    }
    history.replaceState(null, '', location.pathname + location.search);
    hideDetail();
}

function setMode(mode) {
    if (mode === 'flip' && view.mode === 'flip') {
        view.showTest = !view.showTest;
        updateLayers();
        return;
    }
    if (mode === 'flip') view.showTest = false;
    view.mode = mode;
    buildStage();
}
function setMix(x) {
    view.mix = Math.max(0, Math.min(100, x));
    updateLayers();
    $('d-mix').value = String(view.mix);
    $('d-mix-out').textContent = view.mix + '%';
}
function setGain(g) {
    view.gain = Math.max(0, Math.min(6, g));
    updateLayers();
    updateTools();
}

// ---- moving between rows -----------------------------------------------------------------

/// The rows j/k go through: failed, errored, then caught as expected, among those the filter
/// shows.
function worthSequence() { return shownRows.filter(worth); }
function visibleRows() { return shownRows; }
function focusedRow() {
    const a = document.activeElement;
    return a && a.classList && a.classList.contains('row') ? Number(a.dataset.i) : -1;
}
function step(d, seq) {
    if (!seq.length) {
        flash();
        return;
    }
    const current = isOpen() ? view.i : (focusedRow() >= 0 ? focusedRow() : view.i);
    let at = seq.indexOf(current);
    if (at < 0) {
        // From a row outside the sequence: the next one after it in list order.
        const pos = order.indexOf(current);
        const after = seq.filter((i) => order.indexOf(i) > pos);
        at = d > 0 ? (after.length ? seq.indexOf(after[0]) : 0) :
                     (after.length ? seq.indexOf(after[0]) - 1 : seq.length - 1);
        if (at < 0) at = seq.length - 1;
    } else
        at = ((at + d) % seq.length + seq.length) % seq.length;
    const j = seq[at];
    if (isOpen())
        openDetail(j);
    else {
        view.i = j;
        revealRow(j);
    }
}
function flash() {
    const h = isOpen() ? $('d-help') : $('help');
    h.classList.remove('flash');
    void h.offsetWidth;
    h.classList.add('flash');
}

// ---- keys: one table, which the help lines are written from --------------------------------

const KEYS = [
    {keys: ['j', 'n'], where: 'both', help: 'next', run: () => step(1, worthSequence())},
    {
        keys: ['k', 'p'],
        where: 'both',
        help: 'previous row worth looking at',
        run: () => step(-1, worthSequence())
    },
    {
        keys: ['ArrowDown'],
        label: '↓',
        where: 'list',
        help: 'next',
        run: () => step(1, visibleRows())
    },
    {
        keys: ['ArrowUp'],
        label: '↑',
        where: 'list',
        help: 'previous row',
        run: () => step(-1, visibleRows())
    },
    {
        keys: ['Enter'],
        where: 'list',
        help: 'open',
        run: () => openDetail(focusedRow()),
        when: () => focusedRow() >= 0
    },
    {keys: ['/'], where: 'list', help: 'search', run: () => $('f-text').focus()},
    {keys: ['1'], where: 'detail', help: 'side by side', run: () => setMode('side')},
    {keys: ['f'], where: 'detail', help: 'flip', run: () => setMode('flip')},
    {keys: ['a'], where: 'detail', help: 'flicker', run: () => setMode('flicker')},
    {keys: ['s'], where: 'detail', help: 'swipe', run: () => setMode('swipe')},
    {keys: ['o'], where: 'detail', help: 'onion skin', run: () => setMode('onion')},
    {keys: ['c'], where: 'detail', help: 'class overlay', run: () => setMode('classes')},
    {
        keys: ['[', ']'],
        where: 'detail',
        help: 'slider',
        run: (k) => setMix(view.mix + (k === ']' ? 10 : -10))
    },
    {
        keys: ['g', 'G'],
        where: 'detail',
        help: 'diff gain up/down',
        run: (k) => setGain(view.gain + (k === 'g' ? 1 : -1))
    },
    {
        keys: ['+', '=', '-'],
        label: '+/-',
        where: 'detail',
        help: 'zoom at the cursor (or the wheel; drag pans)',
        run: (k) => zoomAtPointer(k === '-' ? -1 : 1)
    },
    {keys: ['0'], where: 'detail', help: 'fit', run: () => fit()},
    {keys: ['w'], where: 'detail', help: 'worst pixel', run: () => worstPixel()},
    {
        keys: ['x', 'X'],
        where: 'detail',
        help: 'next/previous failing region',
        run: (k) => nextRegion(k === 'x' ? 1 : -1)
    },
    {
        keys: ['b'],
        where: 'detail',
        help: 'mark regions',
        run: () => {
            view.boxes = !view.boxes;
            applyTransform();
            updateTools();
        }
    },
    {
        keys: ['m'],
        where: 'detail',
        help: 'loupe',
        run: () => {
            view.loupe = !view.loupe;
            if (!view.loupe) hideLoupe();
            updateTools();
        }
    },
    {
        keys: ['Escape'],
        label: 'Esc',
        where: 'detail',
        help: 'close (or Back)',
        run: () => closeDetail()
    },
];
function zoomAtPointer(d) {
    if (view.pointer)
        zoomStep(d, view.pointer.x, view.pointer.y);
    else
        zoomStep(d);
}
function helpLine(into, where) {
    clear(into);
    const seq = worthSequence();
    const groups = ['fail', 'error', 'caught']
                       .map((k) => [k, seq.filter((i) => kind(rows[i]) === k).length])
                       .filter((g) => g[1]);
    const lead = el('span');
    if (seq.length) {
        lead.appendChild(el('kbd', null, 'j'));
        lead.appendChild(document.createTextNode('/'));
        lead.appendChild(el('kbd', null, 'k'));
        lead.appendChild(document.createTextNode(
            ' go through the rows worth looking at: ' +
            groups.map((g) => g[1] + ' ' + KIND_WORDS[g[0]]).join(', then ') + ' · '));
    } else {
        lead.appendChild(document.createTextNode(
            'j/k have no row to go to: ' +
            (rows.length ? 'every row shown passes, and none is an expected failure' : 'no rows') +
            ' · '));
    }
    into.appendChild(lead);
    KEYS.filter(
            (k) =>
                (k.where === where || k.where === 'both') && k.keys[0] !== 'j' && k.keys[0] !== 'k')
        .forEach((k, n) => {
            if (n) into.appendChild(document.createTextNode(' · '));
            (k.label ? [k.label] : k.keys).forEach((key, m) => {
                if (m) into.appendChild(document.createTextNode('/'));
                into.appendChild(el('kbd', null, key));
            });
            into.appendChild(document.createTextNode(' ' + k.help));
        });
}
function renderHelp() {
    helpLine($('help'), 'list');
    helpLine($('d-help'), 'detail');
}

function isTyping(t) {
    if (!t || !t.tagName) return false;
    if (t.tagName === 'SELECT' || t.tagName === 'TEXTAREA') return true;
    return t.tagName === 'INPUT' && t.type !== 'range' && t.type !== 'button';
}
document.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (isOpen() && e.key === 'Tab') {
        trapTab(e);
        return;
    }
    if (isTyping(e.target)) {
        if (e.key === 'Escape' && e.target.id === 'f-text') {
            e.target.blur();
        }
        return;
    }
    const where = isOpen() ? 'detail' : 'list';
    const entry =
        KEYS.find((k) => k.keys.indexOf(e.key) >= 0 && (k.where === where || k.where === 'both'));
    if (!entry || (entry.when && !entry.when())) return;
    if (e.target.tagName === 'SUMMARY' || (e.target.tagName === 'BUTTON' && e.key === 'Enter'))
        return;
    e.preventDefault();
    entry.run(e.key);
});
/// Tab and Shift+Tab go round the detail view's controls only (the page behind is inert too).
function trapTab(e) {
    const all = Array.prototype.filter.call(
        $('detail').querySelectorAll('button, input, a[href], select, [tabindex]'),
        (x) => !x.disabled && x.offsetParent !== null && x.tabIndex >= 0);
    if (!all.length) return;
    const at = all.indexOf(document.activeElement);
    let next = e.shiftKey ? at - 1 : at + 1;
    if (at < 0) next = 0;
    next = (next + all.length) % all.length;
    e.preventDefault();
    all[next].focus();
}

function copyFrom(button) {
    const text = button.dataset.text;
    const done = () => {
        button.textContent = 'copied';
        setTimeout(() => {
            button.textContent = 'copy';
        }, 1200);
    };
    if (navigator.clipboard && navigator.clipboard.writeText)
        navigator.clipboard.writeText(text).then(done, () => selectCopy(button, done));
    else
        selectCopy(button, done);
}
function selectCopy(button, done) {
    const range = document.createRange();
    range.selectNodeContents(button.parentNode);
    const sel = window.getSelection();
    sel.removeAllRanges();
    sel.addRange(range);
    try {
        document.execCommand('copy');
        done();
    } catch (err) { /* left selected, to copy by hand */
    }
}

document.addEventListener('click', (e) => {
    const t = e.target;
    if (t.closest('button.copy')) {
        copyFrom(t.closest('button.copy'));
        return;
    }
    if (t.closest('details.cmds') || t.closest('a')) return;
    const tr = t.closest('.row');
    if (tr) openDetail(Number(tr.dataset.i));
});
$('d-close').addEventListener('click', closeDetail);
$('d-prev').addEventListener('click', () => step(-1, worthSequence()));
$('d-next').addEventListener('click', () => step(1, worthSequence()));
$('d-zoom-minus').addEventListener('click', () => zoomStep(-1));
$('d-zoom-plus').addEventListener('click', () => zoomStep(1));
$('d-fit').addEventListener('click', fit);
$('d-worst').addEventListener('click', worstPixel);
$('d-region').addEventListener('click', () => nextRegion(1));
$('d-boxes').addEventListener('click', () => {
    view.boxes = !view.boxes;
    applyTransform();
    updateTools();
});
$('d-loupe').addEventListener('click', () => {
    view.loupe = !view.loupe;
    updateTools();
});
$('d-mix').addEventListener('input', (e) => setMix(Number(e.target.value)));
$('d-gain').addEventListener('input', (e) => setGain(Number(e.target.value)));
Array.prototype.forEach.call(document.querySelectorAll('#d-modes button'), (b) => {
    b.addEventListener('click', () => setMode(b.dataset.mode));
});
window.addEventListener('hashchange', onHash);
let listWidth = window.innerWidth;
window.addEventListener('resize', () => {
    if (window.innerWidth !== listWidth) {
        // Rows wrap differently at another width: measure them again.
        listWidth = window.innerWidth;
        heights.fill(0);
        measured = {count: 0, sum: 0};
        Array.from($('rows-body').children).forEach((c) => {
            sizes.unobserve(c);
            sizes.observe(c);
        });
        computeTops();
    }
    scheduleDraw();
    if (isOpen()) layout();
});

renderHeader();
renderList();
renderStatic();
initFilter();
applyFilter();
if (rowFromHash() >= 0) onHash();
}());
