// Static checks of web/: the dashboard must work with no internet, so no file may reference an
// absolute URL (no CDN, no web font, no remote image), every local file index.html references
// must exist, and every vendored library keeps its LICENSE beside it.
import fs from 'node:fs';
import path from 'node:path';

const web = path.resolve(process.argv[2] || 'web');
const problems = [];
const files = [];
(function walk(d) {
  for (const e of fs.readdirSync(d, { withFileTypes: true })) {
    const p = path.join(d, e.name);
    if (e.isDirectory()) walk(p); else files.push(p);
  }
})(web);

// An absolute URL in code or markup (the SVG namespace string is an identifier, not a fetch).
const urlRe = /\b(?:https?:)?\/\/[a-z0-9.-]+\.[a-z]{2,}[^\s"'`)]*/gi;
const allowed = new Set(['http://www.w3.org/2000/svg']);
for (const f of files) {
  if (!/\.(html|js|css|svg|json)$/.test(f)) continue;
  const text = fs.readFileSync(f, 'utf8');
  for (const m of text.matchAll(urlRe)) {
    let u = m[0];
    if (allowed.has(u)) continue;
    // Minified vendored code: only URLs used as loadable resources count (src/href/url()/fetch/import).
    const before = text.slice(Math.max(0, m.index - 12), m.index);
    const vendored = f.includes(`${path.sep}vendor${path.sep}`);
    if (vendored && !/(src=|href=|url\(|fetch\(|import\s|from\s)["'`]?$/.test(before)) continue;
    problems.push(`${path.relative(web, f)}: absolute URL ${u}`);
  }
}

const index = fs.readFileSync(path.join(web, 'index.html'), 'utf8');
for (const m of index.matchAll(/(?:src|href)="([^"#]+)"/g)) {
  const ref = m[1];
  if (ref.startsWith('data:')) continue;
  if (!fs.existsSync(path.join(web, ref))) problems.push(`index.html references missing ${ref}`);
}
const vendorDir = path.join(web, 'vendor');
for (const lib of fs.existsSync(vendorDir) ? fs.readdirSync(vendorDir) : []) {
  if (!fs.existsSync(path.join(vendorDir, lib, 'LICENSE'))) problems.push(`vendor/${lib} has no LICENSE`);
}
for (const p of problems) console.log('FAIL ' + p);
console.log(`${files.length} files checked: ${problems.length ? problems.length + ' problems' : 'no external references'}`);
process.exit(problems.length ? 1 : 0);
