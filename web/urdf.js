// A URDF file read in the page: its links and joints (DOMParser), so an
// arm's base_link and tip_link can be chosen from the links it has. The
// service checks the file itself; this only lists what it contains.

/**
 * The robot's name, links (document order), joints {name, type, parent,
 * child} and root links (no joint's child), or {error} when the text is
 * not a URDF.
 */
export function parseUrdf(text) {
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const broken = doc.getElementsByTagName('parsererror')[0];
  if (broken) return { error: `not well-formed XML: ${broken.textContent.trim().split('\n')[0]}` };
  const robot = doc.documentElement;
  if (robot.localName !== 'robot') return { error: `the root element is <${robot.localName}>, not <robot>` };
  const children = (name) => [...robot.children].filter((e) => e.localName === name);
  const links = children('link').map((l) => l.getAttribute('name')).filter((n) => n);
  const joints = children('joint').map((j) => ({
    name: j.getAttribute('name') ?? '',
    type: j.getAttribute('type') ?? '',
    parent: [...j.children].find((e) => e.localName === 'parent')?.getAttribute('link') ?? '',
    child: [...j.children].find((e) => e.localName === 'child')?.getAttribute('link') ?? '',
  }));
  if (!links.length) return { error: 'the robot has no <link name="…">' };
  const childLinks = new Set(joints.map((j) => j.child));
  return { name: robot.getAttribute('name') ?? '', links, joints, roots: links.filter((l) => !childLinks.has(l)) };
}

/**
 * The links below `base` (depth first, document order), each with its
 * depth in joints, `base` itself first at depth 0.
 */
export function below(urdf, base) {
  const out = [];
  const seen = new Set();
  const walk = (link, depth) => {
    if (seen.has(link)) return;
    seen.add(link);
    out.push({ link, depth });
    for (const j of urdf.joints) if (j.parent === link) walk(j.child, depth + 1);
  };
  if (urdf.links.includes(base)) walk(base, 0);
  return out;
}

/** The base link to propose: `wanted` if the robot has it, else its first root. */
export function proposeBase(urdf, wanted) {
  return urdf.links.includes(wanted) ? wanted : (urdf.roots[0] ?? urdf.links[0]);
}

/**
 * The tip link to propose below `base`: `wanted` if it is there, else the
 * deepest link (the first of the deepest in document order).
 */
export function proposeTip(urdf, base, wanted) {
  const links = below(urdf, base);
  if (links.some((l) => l.link === wanted && l.depth > 0)) return wanted;
  return links.reduce((best, l) => (l.depth > best.depth ? l : best), links[0] ?? { link: '', depth: 0 }).link;
}

/** The file name at the end of a path (either slash). */
export const fileName = (path) => String(path).split(/[\\/]/).pop();
