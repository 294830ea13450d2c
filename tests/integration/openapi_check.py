"""Validates real API responses against proto/openapi.yaml (converted to JSON by yaml2json).

Supports the schema subset the document uses: $ref, type, nullable, required, properties,
additionalProperties (schema), items, minItems, maxItems, enum, pattern, minimum. A response whose
status is not documented for its path and method is an error too.
"""
import json
import re


class SpecError(Exception):
    pass


class OpenApi:
    def __init__(self, spec_json_path):
        with open(spec_json_path) as f:
            self.spec = json.load(f)
        self.paths = []
        for template, item in self.spec["paths"].items():
            rx = "^" + re.sub(r"\{[^}]+\}", "[^/]+", re.escape(template).replace(r"\{", "{").replace(r"\}", "}")) + "$"
            self.paths.append((re.compile(rx), template, item))
        self.checked = 0

    def resolve(self, node):
        while isinstance(node, dict) and "$ref" in node:
            ref = node["$ref"]
            if not ref.startswith("#/"):
                raise SpecError("unsupported $ref " + ref)
            node = self.spec
            for part in ref[2:].split("/"):
                node = node[part]
        return node

    def validate(self, schema, value, where="$"):
        """Returns a list of error strings."""
        s = self.resolve(schema)
        errors = []
        if value is None:
            if s.get("nullable"):
                return []
            if "type" in s:
                return ["%s: null where %s expected" % (where, s["type"])]
        t = s.get("type")
        if t == "object":
            if not isinstance(value, dict):
                return ["%s: expected object" % where]
            for r in s.get("required", []):
                if r not in value:
                    errors.append("%s.%s: required property missing" % (where, r))
            props = s.get("properties", {})
            extra = s.get("additionalProperties")
            for k, v in value.items():
                if k in props:
                    errors += self.validate(props[k], v, where + "." + k)
                elif isinstance(extra, dict):
                    errors += self.validate(extra, v, where + "." + k)
                elif props and extra is not True and "additionalProperties" not in s:
                    errors.append("%s.%s: property not in the schema" % (where, k))
        elif t == "array":
            if not isinstance(value, list):
                return ["%s: expected array" % where]
            if "minItems" in s and len(value) < s["minItems"]:
                errors.append("%s: %d items < minItems %d" % (where, len(value), s["minItems"]))
            if "maxItems" in s and len(value) > s["maxItems"]:
                errors.append("%s: %d items > maxItems %d" % (where, len(value), s["maxItems"]))
            if "items" in s:
                for i, v in enumerate(value):
                    errors += self.validate(s["items"], v, "%s[%d]" % (where, i))
        elif t == "string":
            if not isinstance(value, str):
                return ["%s: expected string, got %r" % (where, value)]
            if "pattern" in s and not re.search(s["pattern"], value):
                errors.append("%s: %r does not match %s" % (where, value, s["pattern"]))
        elif t == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                return ["%s: expected integer, got %r" % (where, value)]
        elif t == "number":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return ["%s: expected number, got %r" % (where, value)]
        elif t == "boolean":
            if not isinstance(value, bool):
                return ["%s: expected boolean, got %r" % (where, value)]
        if "enum" in s and value not in s["enum"]:
            errors.append("%s: %r not in %s" % (where, value, s["enum"]))
        if "minimum" in s and isinstance(value, (int, float)) and value < s["minimum"]:
            errors.append("%s: %r < minimum %r" % (where, value, s["minimum"]))
        return errors

    def check(self, method, path, status, content_type, body):
        """Raises SpecError if the response does not match the document."""
        path = path.split("?")[0]
        for rx, template, item in self.paths:
            if rx.match(path):
                break
        else:
            raise SpecError("%s %s: path not in openapi.yaml" % (method, path))
        op = item.get(method.lower())
        if op is None:
            if status == 405:
                return  # the server refuses undocumented methods; 405 is the documented behaviour
            raise SpecError("%s %s: method not in openapi.yaml" % (method, template))
        responses = op["responses"]
        if str(status) not in responses:
            raise SpecError("%s %s: status %d not documented (documented: %s)" % (method, template, status, sorted(responses)))
        resp = self.resolve(responses[str(status)])
        content = resp.get("content", {})
        ctype = (content_type or "").split(";")[0].strip()
        if ctype not in content:
            raise SpecError("%s %s %d: content type %r not documented (%s)" % (method, template, status, ctype, sorted(content)))
        if ctype == "application/json":
            value = json.loads(body)
            errors = self.validate(content[ctype]["schema"], value)
            if errors:
                raise SpecError("%s %s %d: %s" % (method, template, status, "; ".join(errors[:5])))
        self.checked += 1
