// The page half of the sample's web build: the JavaScript functions that
// src/main.rs (module `web`) and src/gpu/stage.rs (module `js`) import, and
// the files a head is read from. Registered with miniquad's plugin API; load
// after gl.js, then call skin_web_start("skin-sample.wasm") (it fetches the
// head's files, then calls gl.js's load()).
//
// Files (docs/WEB.md, "Heads in the browser"): before the wasm starts, the
// page fetches what ?head= names and what that file names in turn (an
// OBJ's mtllib, the MTL's colour and normal maps; a glTF's buffers and
// images), and the texture options (?albedo= ...), or takes the files
// dropped on it; the wasm then reads them by path through
// skin_web_file_size / skin_web_file_read, as the desktop reads a disk.
//
// What the page offers a test, on window.skinStats:
//   frames   frames drawn so far
//   last     {frame, interval_ms, cpu_ms, yaw, pitch, distance} of the last one
//   summary  the JSON summary of a ?frames=N run (the desktop prints it on
//            stdout), also logged as one console line "skin-sample summary {...}"
//   webgl    the WebGL version of the context (1 or 2)
//   errors   messages the sample reported (also sent to console.error)
//   notes    the loader's notes (also sent to console.log)
//   files    {path: bytes or the failed fetch's HTTP status} of the head's files
//   progress the first progress line shown for each file fetched
"use strict";

(function () {
    const stats = {
        frames: 0, last: null, summary: null, webgl: null, errors: [], notes: [], files: {}, progress: [],
    };
    window.skinStats = stats;

    // The plugin's version: src/main.rs exports skin_web_crate_version, and
    // miniquad's init_plugins logs an error when the two differ.
    const PLUGIN_VERSION = 2;

    const status = () => document.getElementById("status");
    const decoder = new TextDecoder("utf-8");
    const encoder = new TextEncoder();
    // wasm_memory is gl.js's global, set before any import runs.
    const text = (ptr, len) => decoder.decode(new Uint8Array(wasm_memory.buffer, ptr, len).slice());
    // The query the sample parses: the page's, or (after a drop) one that
    // names the dropped files. Set by skin_web_start before the wasm runs.
    let query = encoder.encode(window.location.search);

    // The head's files, by path (lexical() of the path the query, the
    // head's file or the drop names them by): a Uint8Array, or a number for
    // a fetch that failed (the HTTP status, or 0 for a network error).
    const files = new Map();
    // What skin_web_file_size answers for a path the page does not hold and
    // for a fetch that failed without a status (src/main.rs NOT_HELD,
    // FETCH_FAILED); a failed fetch with a status answers minus the status.
    const NOT_HELD = -1;
    const FETCH_FAILED = -2;
    const held = (path) => files.get(lexical(path));

    function report(msg) {
        stats.errors.push(msg);
        console.error(msg);
        const s = status();
        if (s) {
            s.textContent = msg;
            s.className = "error";
        }
    }

    function register_plugin(importObject) {
        const env = importObject.env;

        env.skin_web_query_len = () => query.length;
        env.skin_web_query_write = (dst, len) => {
            new Uint8Array(wasm_memory.buffer, dst, len).set(query.subarray(0, len));
        };

        // A throwaway canvas, so the page's own canvas gets its context
        // (and its attributes, below) only once the version is chosen.
        env.skin_web_has_webgl2 = () => {
            const probe = document.createElement("canvas").getContext("webgl2");
            if (!probe) {
                return false;
            }
            const lose = probe.getExtension("WEBGL_lose_context");
            if (lose) {
                lose.loseContext();
            }
            return true;
        };

        env.skin_web_error = (ptr, len) => report(text(ptr, len));

        env.skin_web_note = (ptr, len) => {
            const line = text(ptr, len);
            stats.notes.push(line);
            console.log(line);
        };

        env.skin_web_file_size = (ptr, len) => {
            const f = held(text(ptr, len));
            if (f === undefined) {
                return NOT_HELD;
            }
            if (typeof f === "number") {
                return f > 0 ? -f : FETCH_FAILED;
            }
            return f.length;
        };
        env.skin_web_file_read = (ptr, len, dst, dst_len) => {
            const f = held(text(ptr, len));
            if (f instanceof Uint8Array) {
                new Uint8Array(wasm_memory.buffer, dst, dst_len).set(f.subarray(0, dst_len));
            }
        };
        let names = new Uint8Array(0);
        env.skin_web_file_names_len = () => {
            const list = [...files.entries()].filter(([, f]) => f instanceof Uint8Array).map(([k]) => k);
            names = encoder.encode(list.join("\n"));
            return names.length;
        };
        env.skin_web_file_names_write = (dst, len) => {
            new Uint8Array(wasm_memory.buffer, dst, len).set(names.subarray(0, len));
        };

        // src/app/clock.rs: monotonic milliseconds, finer than gl.js's Date.now().
        env.skin_web_now_ms = () => performance.now();

        env.skin_web_frame = (frame, interval_ms, cpu_ms, yaw, pitch, distance) => {
            stats.frames = frame + 1;
            stats.last = { frame, interval_ms, cpu_ms, yaw, pitch, distance };
            if (frame === 0) {
                const s = status();
                if (s && s.className !== "error") {
                    s.style.display = "none";
                }
            }
        };

        env.skin_web_summary = (ptr, len) => {
            const line = text(ptr, len);
            stats.summary = JSON.parse(line);
            console.log("skin-sample summary " + line);
        };

        // src/gpu/gl/glcheck.rs reads GL errors; gl.js 0.4.11 has no glGetError.
        if (!env.glGetError) {
            env.glGetError = () => gl.getError();
        }

        // gl.js creates the context with the browser's default attributes:
        // antialiased and translucent. The desktop window has one sample
        // per pixel (Conf::sample_count 1) and is opaque, so the context is
        // made here first with those attributes; gl.js's getContext then
        // returns this same context. WebGL1 draws the head's 32-bit indices
        // only with OES_element_index_uint, which gl.js does not enable.
        // miniquad 0.4.11 allocates depth render textures with the unsized
        // internal format DEPTH_COMPONENT, which WebGL1's depth-texture
        // extension takes and WebGL2 rejects (INVALID_VALUE): WebGL2 needs
        // the sized DEPTH_COMPONENT16 for the same UNSIGNED_SHORT texels.
        // The float targets of src/gpu/programs/post.rs each have one.
        const GL_DEPTH_COMPONENT = 0x1902;
        const GL_DEPTH_COMPONENT16 = 0x81a5;
        const tex_image_2d = env.glTexImage2D;
        env.glTexImage2D = (target, level, internal, w, h, border, format, type, pixels) => {
            if (stats.webgl === 2 && internal === GL_DEPTH_COMPONENT) {
                internal = GL_DEPTH_COMPONENT16;
            }
            tex_image_2d(target, level, internal, w, h, border, format, type, pixels);
        };

        const init_webgl = env.init_webgl;
        env.init_webgl = (version) => {
            const canvas = document.querySelector("#glcanvas");
            const attributes = { antialias: false, alpha: false, depth: true, stencil: false };
            canvas.getContext(version === 1 ? "webgl" : "webgl2", attributes);
            init_webgl(version);
            stats.webgl = version;
            // WebGL2 renders into RGBA16F only with EXT_color_buffer_float
            // (the HDR target and screen-space scattering); where it is
            // missing the Rust side finds the framebuffer incomplete and
            // falls back (src/shading/technique.rs effective()).
            if (version === 2) {
                stats.float_targets = gl.getExtension("EXT_color_buffer_float") !== null;
            }
            if (version === 1 && !gl.getExtension("OES_element_index_uint")) {
                report("WebGL1 without OES_element_index_uint: the head's 32-bit indices cannot be drawn");
            }
        };
    }

    // miniquad 0.4.11 cannot rebuild its GPU resources after a context loss
    // (its Stage is built once, by start), so a lost context gets a clear
    // message instead of a silently blank canvas. Not an error of the page:
    // the GPU or the browser took the context away.
    function notice(msg) {
        stats.notices = (stats.notices || []).concat([msg]);
        console.warn(msg);
        const s = status();
        if (s) {
            s.textContent = msg;
            s.className = "error";
        }
    }
    const canvas = document.querySelector("#glcanvas");
    if (canvas) {
        canvas.addEventListener("webglcontextlost", () =>
            notice("The GPU reset this page's WebGL context: reload the page to continue."));
        canvas.addEventListener("webglcontextrestored", () =>
            notice("WebGL is back, but the sample cannot rebuild its resources: reload the page."));
    }

    window.addEventListener("error", (e) => report("page error: " + e.message));
    window.addEventListener("unhandledrejection", (e) => report("page error: " + e.reason));

    miniquad_add_plugin({ register_plugin, name: "skin_web", version: PLUGIN_VERSION });

    // --- The head's files ---------------------------------------------------

    // src/assets/import/files.rs lexical(): "." dropped, ".." takes away
    // the component before it, so both sides name a file alike.
    function lexical(path) {
        const out = [];
        for (const part of path.split("/")) {
            if (part === "" || part === ".") {
                continue;
            }
            if (part === ".." && out.length > 0 && out[out.length - 1] !== "..") {
                out.pop();
            } else {
                out.push(part);
            }
        }
        return (path.startsWith("/") ? "/" : "") + out.join("/");
    }

    const folder_of = (path) => path.slice(0, path.lastIndexOf("/") + 1);
    const extension = (path) => path.slice(path.lastIndexOf(".") + 1).toLowerCase();
    // A path as a URL relative to the page: each part escaped.
    const url_of = (path) => path.split("/").map(encodeURIComponent).join("/");
    const MB = 1024 * 1024;
    const megabytes = (n) => (n / MB).toFixed(1);

    // Fetches `url` into files[path], showing progress; a failure is kept as
    // its status for the sample to report (it names the file).
    async function fetch_file(path, url) {
        const key = lexical(path);
        if (files.has(key)) {
            return files.get(key);
        }
        const s = status();
        const show = (got, total) => {
            if (s && s.className !== "error") {
                const of = total ? ` of ${megabytes(total)}` : "";
                s.textContent = `Loading ${path}: ${megabytes(got)}${of} MB`;
                if (got === 0) {
                    stats.progress.push(s.textContent);
                }
            }
        };
        let result;
        try {
            const response = await fetch(url);
            if (!response.ok) {
                result = response.status;
            } else {
                const total = Number(response.headers.get("content-length")) || 0;
                const reader = response.body.getReader();
                const parts = [];
                let got = 0;
                show(0, total);
                for (;;) {
                    const { done, value } = await reader.read();
                    if (done) {
                        break;
                    }
                    parts.push(value);
                    got += value.length;
                    show(got, total);
                }
                result = new Uint8Array(got);
                let at = 0;
                for (const p of parts) {
                    result.set(p, at);
                    at += p.length;
                }
            }
        } catch (e) {
            result = 0;
        }
        files.set(key, result);
        stats.files[key] = result instanceof Uint8Array ? result.length : "failed: " + result;
        return result;
    }

    // Text without a UTF-8 byte order mark.
    const text_of = (bytes) => decoder.decode(bytes).replace(/^\uFEFF/, "");

    // src/assets/import/obj.rs texture_file_name(): an MTL map's value less
    // its options (-bm 0.5, -s 1 1 1, ...): the file name, spaces and all.
    function texture_file_name(value) {
        const ARGS = { "-o": 3, "-s": 3, "-t": 3, "-mm": 2 };
        const ONE = ["-bm", "-boost", "-blendu", "-blendv", "-clamp", "-cc", "-imfchan", "-texres", "-type"];
        let rest = value.trim();
        while (rest.startsWith("-")) {
            const split = (r) => {
                const m = r.match(/^(\S*)\s+([\s\S]*)$/);
                return m ? [m[1], m[2]] : [r, ""];
            };
            let [option, after] = split(rest);
            const max = ARGS[option] || (ONE.includes(option) ? 1 : 3);
            rest = after.trimStart();
            for (let k = 0; k < max; k++) {
                const [arg, next] = split(rest);
                const is_argument = !isNaN(parseFloat(arg)) && isFinite(arg)
                    || arg === "on" || arg === "off"
                    || (option === "-imfchan" && arg.length === 1)
                    || option === "-type";
                if (!is_argument || next === "") {
                    break;
                }
                rest = next.trimStart();
            }
        }
        return rest;
    }

    // Where an MTL's or OBJ's file name points, as src/assets/import/obj.rs
    // find_file() looks first: as written (Windows separators turned), or
    // by its name alone when written as an absolute path.
    function beside(dir, name) {
        const forward = name.replace(/\\/g, "/");
        if (forward.startsWith("/") || /^[A-Za-z]:/.test(forward)) {
            return dir + forward.slice(forward.lastIndexOf("/") + 1);
        }
        return dir + forward;
    }

    // An OBJ's MTLs and the maps they name (the colour and normal maps the
    // sample reads: map_Kd, norm, map_Kn, map_Bump, bump).
    async function fetch_obj_files(path, bytes) {
        const dir = folder_of(path);
        const libs = text_of(bytes).split(/\r?\n|\r/)
            .map((l) => l.trim())
            .filter((l) => /^mtllib\s/.test(l))
            .map((l) => l.slice(6).trim());
        for (const lib of libs) {
            const mtl_path = beside(dir, lib);
            const mtl = await fetch_file(mtl_path, url_of(mtl_path));
            if (!(mtl instanceof Uint8Array)) {
                continue;
            }
            const mtl_dir = folder_of(mtl_path);
            for (const line of text_of(mtl).split(/\r?\n|\r/)) {
                const m = line.trim().match(/^(\S+)\s+(.+)$/);
                if (m && ["map_kd", "norm", "map_kn", "map_bump", "bump"].includes(m[1].toLowerCase())) {
                    const map = beside(mtl_dir, texture_file_name(m[2]));
                    await fetch_file(map, url_of(map));
                }
            }
        }
    }

    // A glTF's JSON: a .gltf's text, or a GLB's first chunk; null if neither.
    function gltf_json(bytes) {
        try {
            const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
            if (bytes.length >= 20 && view.getUint32(0, true) === 0x46546c67) {
                const length = view.getUint32(12, true);
                return JSON.parse(decoder.decode(bytes.subarray(20, 20 + length)));
            }
            return JSON.parse(text_of(bytes));
        } catch (e) {
            return null;
        }
    }

    // A glTF's buffers and images in files beside it (not data: URIs, not
    // URLs: the reader refuses those). URIs are written percent-encoded;
    // the reader decodes them into file names (src/assets/import/gltf.rs
    // uri_to_path).
    async function fetch_gltf_files(path, doc) {
        const dir = folder_of(path);
        const uris = [...(doc.buffers || []), ...(doc.images || [])]
            .map((b) => b && b.uri)
            .filter((u) => typeof u === "string" && !/^[A-Za-z][A-Za-z0-9+.-]*:/.test(u));
        for (const uri of uris) {
            let name;
            try {
                name = decodeURIComponent(uri);
            } catch (e) {
                continue;
            }
            await fetch_file(dir + name, url_of(dir) + uri);
        }
    }

    // The texture options, as the command line names them.
    const TEXTURE_OPTIONS = ["albedo", "normal", "epidermal", "subdermal", "thickness"];

    // ?head=URL: the head, what it names, the texture options.
    async function fetch_query_files(params) {
        const head = params.get("head");
        if (!head) {
            return;
        }
        const bytes = await fetch_file(head, url_of(lexical(head)));
        if (bytes instanceof Uint8Array) {
            if (["glb", "gltf"].includes(extension(head))) {
                const doc = gltf_json(bytes);
                if (doc) {
                    await fetch_gltf_files(lexical(head), doc);
                }
            } else {
                await fetch_obj_files(lexical(head), bytes);
            }
        }
        for (const option of TEXTURE_OPTIONS) {
            const url = params.get(option);
            if (url) {
                await fetch_file(url, url_of(lexical(url)));
            }
        }
    }

    // --- Dropped files -----------------------------------------------------
    //
    // The Stage is built once (miniquad 0.4.11's start), so a dropped head
    // starts the page afresh: the files wait in IndexedDB across the reload,
    // and the new page reads them as it would fetched ones, under dropped/.

    const DB = "skin-sample";
    const STORE = "dropped";
    const DROPPED = "dropped";
    const HEAD_EXTENSIONS = ["obj", "glb", "gltf"];

    function database() {
        return new Promise((resolve, reject) => {
            const open = indexedDB.open(DB, 1);
            open.onupgradeneeded = () => open.result.createObjectStore(STORE);
            open.onsuccess = () => resolve(open.result);
            open.onerror = () => reject(open.error);
        });
    }

    function transaction(db, mode, work) {
        return new Promise((resolve, reject) => {
            const t = db.transaction(STORE, mode);
            const result = work(t.objectStore(STORE));
            t.oncomplete = () => resolve(result.result === undefined ? result : result.result);
            t.onerror = () => reject(t.error);
        });
    }

    async function on_drop(e) {
        e.preventDefault();
        // gl.js's own window.ondrop would copy every file into the wasm too.
        e.stopPropagation();
        const dropped = [...e.dataTransfer.files];
        if (!dropped.some((f) => HEAD_EXTENSIONS.includes(extension(f.name)))) {
            report("Drop a head (an .obj, .glb or .gltf file) with its PNG or JPEG maps; got: "
                + (dropped.map((f) => f.name).join(", ") || "nothing"));
            return;
        }
        const s = status();
        if (s) {
            s.style.display = "";
            s.className = "";
            s.textContent = `Reading ${dropped.length} dropped files\u2026`;
        }
        const db = await database();
        await transaction(db, "readwrite", (store) => {
            store.clear();
            for (const f of dropped) {
                store.put(f, f.name);
            }
            return {};
        });
        const params = new URLSearchParams(window.location.search);
        for (const key of ["head", DROPPED, ...TEXTURE_OPTIONS]) {
            params.delete(key);
        }
        params.set(DROPPED, "1");
        window.location.search = "?" + params.toString();
    }

    // A dropped head's maps when it names none itself (a GLB without
    // images, an OBJ without an MTL): by their names, a normal map ("normal",
    // "nrm", "tangent", "_n.") and a colour map (any other image but
    // specular, roughness, displacement and other data maps).
    function guess_maps(names) {
        const images = names.filter((n) => ["png", "jpg", "jpeg"].includes(extension(n)));
        const normal = images.find((n) => /normal|nrm|tangent|_n\./i.test(n));
        const data = /spec|rough|metal|disp|height|bump|ao\b|occlusion|gloss|normal|nrm|tangent|_n\./i;
        const albedo = images.find((n) => !data.test(n));
        return { albedo, normal };
    }

    async function read_dropped(params) {
        const db = await database();
        const keys = await transaction(db, "readonly", (store) => store.getAllKeys());
        const names = [];
        for (const name of keys) {
            const blob = await transaction(db, "readonly", (store) => store.get(name));
            files.set(lexical(`${DROPPED}/${name}`), new Uint8Array(await blob.arrayBuffer()));
            stats.files[`${DROPPED}/${name}`] = blob.size;
            names.push(name);
        }
        const head = names.find((n) => HEAD_EXTENSIONS.includes(extension(n)));
        params.delete(DROPPED);
        if (!head) {
            report("The dropped files are gone (cleared by the browser): drop the head again.");
            return;
        }
        params.set("head", `${DROPPED}/${head}`);
        const bytes = files.get(lexical(`${DROPPED}/${head}`));
        const names_maps = HEAD_EXTENSIONS.slice(1).includes(extension(head))
            ? !!(gltf_json(bytes) || {}).images
            : names.some((n) => extension(n) === "mtl");
        if (!names_maps) {
            const { albedo, normal } = guess_maps(names);
            if (albedo) {
                params.set("albedo", `${DROPPED}/${albedo}`);
            }
            if (normal) {
                params.set("normal", `${DROPPED}/${normal}`);
            }
        }
    }

    window.addEventListener("dragover", (e) => e.preventDefault(), true);
    window.addEventListener("drop", (e) => on_drop(e).catch((err) => report("drop: " + err)), true);

    // Fetches (or reads back the dropped) head files, then starts the wasm.
    window.skin_web_start = async function (wasm) {
        const params = new URLSearchParams(window.location.search);
        try {
            if (params.has(DROPPED)) {
                await read_dropped(params);
                query = encoder.encode("?" + params.toString());
            } else {
                await fetch_query_files(params);
            }
        } catch (e) {
            report("loading the head's files: " + e);
        }
        const s = status();
        if (s && s.className !== "error") {
            s.textContent = params.get("head") ? "Preparing the head\u2026" : "Loading the sample\u2026";
        }
        load(wasm);
    };
})();
