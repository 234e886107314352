// What the checks share: a decoder per channel made from the channel's own
// schema text (OMG IDL with @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization, as Foxglove decodes it), and the
// comparison of a decoded message with amc-monitor echo --json's object of
// the same sample, field by field along the schema.
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";

const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

export function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exit(1);
}

// A decoder for one channel: { decode(bytes) -> object, definitions, root }.
export function decoderFor(schemaName, schemaText) {
  const definitions = parseIDL(schemaText);
  const reader = new MessageReader(schemaName, definitions);
  return {
    root: schemaName,
    definitions,
    decode: (bytes) => reader.readMessage(bytes),
  };
}

function structOf(definitions, name) {
  const d = definitions.find((x) => x.name === name && x.aggregatedKind === "struct");
  if (!d) throw new Error(`no struct ${name} in the schema`);
  return d;
}

function enumValue(definitions, enumType, enumerator) {
  const e = definitions.find((x) => x.name === enumType);
  const c = e?.definitions.find((x) => x.name === enumerator);
  return c === undefined ? undefined : c.value;
}

// One value of a field: the echoed JSON value against the decoded one.
function sameValue(field, echoed, decoded, definitions, path, out) {
  if (field.isComplex) return sameStruct(field.type, echoed, decoded, definitions, path, out);
  if (field.enumType !== undefined) {
    const v = enumValue(definitions, field.enumType, echoed);
    if (v !== decoded) out.push(`${path}: echo says ${echoed} (${v}), decoded ${decoded}`);
    return;
  }
  if (typeof decoded === "bigint") {
    if (!Number.isSafeInteger(echoed) || BigInt(echoed) !== decoded) {
      out.push(`${path}: echo says ${echoed}, decoded ${decoded}`);
    }
    return;
  }
  if (typeof decoded === "number" && !Number.isFinite(decoded)) {
    if (echoed !== null) out.push(`${path}: echo says ${echoed}, decoded ${decoded}`);  // echo writes null
    return;
  }
  if (echoed !== decoded) out.push(`${path}: echo says ${JSON.stringify(echoed)}, decoded ${decoded}`);
}

function sameStruct(typeName, echoed, decoded, definitions, path, out) {
  const def = structOf(definitions, typeName);
  const fields = def.definitions.filter((f) => !f.isConstant);
  const names = fields.map((f) => f.name).sort();
  const echoedNames = Object.keys(echoed).sort();
  if (JSON.stringify(names) !== JSON.stringify(echoedNames)) {
    out.push(`${path || typeName}: fields ${echoedNames} in echo, ${names} in the schema`);
    return;
  }
  for (const f of fields) {
    const p = path ? `${path}.${f.name}` : f.name;
    if (f.isArray) {
      const a = echoed[f.name], b = Array.from(decoded[f.name]);
      if (!Array.isArray(a) || a.length !== b.length) {
        out.push(`${p}: ${a?.length} elements in echo, ${b.length} decoded`);
        continue;
      }
      for (let i = 0; i < a.length; ++i) sameValue(f, a[i], b[i], definitions, `${p}[${i}]`, out);
    } else {
      sameValue(f, echoed[f.name], decoded[f.name], definitions, p, out);
    }
  }
}

// The differences between an echoed object and a decoded message of a decoder's root type; [] when equal.
export function differences(decoder, echoed, decoded) {
  const out = [];
  sameStruct(decoder.root, echoed, decoded, decoder.definitions, "", out);
  return out;
}

// Lines of a JSON-lines file as objects.
export function jsonLines(text) {
  return text.split("\n").filter((l) => l.trim() !== "").map((l) => JSON.parse(l));
}

// The ballbot's tilt from its state, as its model computes it (b = R e_z,
// R = Rz(th_z) Ry(th_y) Rx(th_x): tilt = atan2(|b_xy|, b_z)).
export function ballbotTilt(x) {
  const sx = Math.sin(x[0]), cx = Math.cos(x[0]), sy = Math.sin(x[2]), cy = Math.cos(x[2]);
  return Math.atan2(Math.sqrt(sy * cx * sy * cx + sx * sx), cy * cx);
}

// The angle between a pose's local z axis and the world's z axis.
export function tiltOfOrientation(q) {
  // Third column of the rotation matrix of q = (x, y, z, w).
  const bx = 2 * (q.x * q.z + q.w * q.y);
  const by = 2 * (q.y * q.z - q.w * q.x);
  const bz = 1 - 2 * (q.x * q.x + q.y * q.y);
  return Math.atan2(Math.hypot(bx, by), bz);
}
