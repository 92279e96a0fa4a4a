// Where a JSON pointer (RFC 6901) lies in a JSON text: a small parser that
// records the character range of every value (for an object member, from
// its key to the end of its value), so an API error's `pointer` can be
// highlighted in the editor and named by its line.

/** Escapes one reference token of a JSON pointer. */
function token(key) {
  return String(key).replaceAll('~', '~0').replaceAll('/', '~1');
}

/**
 * The ranges of every pointer in `text`, a Map from pointer to
 * {start, end} (character offsets); empty if `text` is not JSON.
 */
export function locate(text) {
  const ranges = new Map();
  let i = 0;
  const ws = () => { while (i < text.length && ' \t\r\n'.includes(text[i])) i++; };
  const fail = () => { throw new SyntaxError(`unexpected character at ${i}`); };
  const string = () => {
    const start = i;
    if (text[i] !== '"') fail();
    i++;
    while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
    if (i >= text.length) fail();
    i++;
    return JSON.parse(text.slice(start, i));
  };
  const value = (pointer, from) => {
    ws();
    const start = i;
    const c = text[i];
    if (c === '{') {
      i++;
      ws();
      if (text[i] === '}') i++;
      else {
        for (;;) {
          ws();
          const keyStart = i;
          const key = string();
          ws();
          if (text[i] !== ':') fail();
          i++;
          value(`${pointer}/${token(key)}`, keyStart);
          ws();
          if (text[i] === ',') { i++; continue; }
          if (text[i] === '}') { i++; break; }
          fail();
        }
      }
    } else if (c === '[') {
      i++;
      ws();
      if (text[i] === ']') i++;
      else {
        for (let n = 0; ; n++) {
          value(`${pointer}/${n}`);
          ws();
          if (text[i] === ',') { i++; continue; }
          if (text[i] === ']') { i++; break; }
          fail();
        }
      }
    } else if (c === '"') {
      string();
    } else {
      while (i < text.length && !',]} \t\r\n'.includes(text[i])) i++;
      if (i === start) fail();
    }
    ranges.set(pointer, { start: from ?? start, end: i });
  };
  try {
    value('');
  } catch {
    return new Map();
  }
  return ranges;
}

/**
 * The range of `pointer` in `text`, or of its nearest ancestor that is
 * there (a missing field points into its parent); null if none is.
 */
export function find(text, pointer) {
  const ranges = locate(text);
  let p = pointer;
  for (;;) {
    if (ranges.has(p)) return { ...ranges.get(p), exact: p === pointer, pointer: p };
    if (p === '') return null;
    p = p.slice(0, p.lastIndexOf('/'));
  }
}

/** The 1-based line of character offset `at` in `text`. */
export function lineOf(text, at) {
  let line = 1;
  for (let i = 0; i < at && i < text.length; i++) if (text[i] === '\n') line++;
  return line;
}
