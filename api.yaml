openapi: 3.1.0
info:
  title: dim characterization service
  version: 0.1.0
  description: |
    Submit a discrete interlocking material, follow the characterization (thousands of
    native-scale probes run by workers through a job queue), and fetch its strain-space
    boundary meshes and directional limits; then run macro-scale shell simulations held inside
    those boundaries.

    Errors are always JSON `{"error": {"code", "message", "field"}}` (the `Error` schema)
    with a 4xx status for client mistakes, 503 `busy` when the database (or, for submissions,
    validation) is saturated and a retry will do, and 500 `internal` for a fault of the
    server. Each operation lists the error statuses it can answer; besides those, an unknown
    path answers 404 `not_found` and a known path with another method 405
    `method_not_allowed`. Request bodies are limited to 8 MiB (413 `body_too_large` beyond),
    request targets to 8 KiB (414 `uri_too_long`), header sections to 100 lines and 32 KiB
    (431 `headers_too_large`), and a whole request to 60 s (408 `request_timeout`); a client
    that takes over 10 s to send a request's head, or stays idle that long between requests,
    is disconnected. Error fields name at most 128 characters of a JSON path (a longer path
    is cut and ends in `…`). When the server has `DIM_API_TOKEN` set, POST and DELETE on the
    routes below need `Authorization: Bearer <token>` (the scheme's name in any case).

    What is not HTTP/1.1 at all (a request line that does not parse, a target over 64 KiB,
    a header section over 1,000 lines or about 400 KiB) is refused by the HTTP parser with
    400, 414 or 431 and no body.

    Not part of this API: the HTML pages the same server answers for people (`GET /`,
    `/submit`, `/materials/{id}`, `/simulations/{id}` and their scripts under `/assets/`),
    which read the routes below.
servers:
  - url: http://127.0.0.1:8080
paths:
  /healthz:
    get:
      summary: Liveness, including a database round trip.
      operationId: healthz
      responses:
        "200":
          description: The service and its database answer.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties:
                  status: { type: string, const: ok }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials:
    post:
      summary: Submit a material for characterization.
      description: |
        The spec and sampling are validated by the physics pipeline; every problem is listed in
        `error.details`. An identical spec and sampling submitted before returns the existing
        material with 200 instead of 202; if that material had failed or was cancelled, its
        unfinished probes are queued again (finished probes are kept) and the answer is 202.
        Validation builds the material's contact geometry and checks its rest state for
        intersections; the server runs a bounded number at once (as many as its worker
        threads, at least 2), and a submission that waits more than 10 s for a turn is
        refused with 503 `busy` (retry shortly).
      operationId: submitMaterial
      security: [{ bearer: [] }, {}]
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/Submission" }
      responses:
        "202":
          description: Accepted; the characterization runs in the background.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Material" }
        "200":
          description: The same spec and sampling was submitted before; this is that material.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Material" }
        "400": { $ref: "#/components/responses/MalformedJson" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/TooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Invalid" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
    get:
      summary: List materials, newest first.
      operationId: listMaterials
      parameters:
        - name: limit
          in: query
          required: false
          schema: { type: integer, minimum: 1, maximum: 1000, default: 100 }
      responses:
        "200":
          description: The materials (without their probe errors).
          content:
            application/json:
              schema:
                type: object
                required: [materials]
                properties:
                  materials:
                    type: array
                    items: { $ref: "#/components/schemas/Material" }
        "400": { $ref: "#/components/responses/BadParameter" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A material's status, progress and errors.
      operationId: getMaterial
      responses:
        "200":
          description: The material.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Material" }
        "404": { $ref: "#/components/responses/NotFound" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
    delete:
      summary: Cancel a running material, or remove a finished one.
      description: |
        A queued or running material is cancelled: its queued jobs are removed and running ones
        abandoned (their results are refused); it stays listed as `cancelled`. A done, failed or
        cancelled material is removed with everything stored for it: probe results, boundary
        meshes, limits, plots, and the simulations over it. Deleting a running material twice
        thus cancels, then removes it.
      operationId: deleteMaterial
      security: [{ bearer: [] }, {}]
      responses:
        "200":
          description: Cancelled.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Material" }
        "204":
          description: Removed, with its results and files.
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials/{id}/spec:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: The canonical material spec the material was submitted with.
      operationId: getMaterialSpec
      responses:
        "200":
          description: The spec (defaults filled in), as `dim validate` takes it.
          content:
            application/json:
              schema: { type: object }
        "404": { $ref: "#/components/responses/NotFound" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials/{id}/boundaries/{space}:
    parameters:
      - $ref: "#/components/parameters/Id"
      - name: space
        in: path
        required: true
        description: "`stretch` (in-plane Green strain Exx, Eyy, Exy) or `bend` (curvature κxx, κyy, κxy)."
        schema: { type: string, enum: [stretch, bend] }
    get:
      summary: A boundary mesh of the material's feasible set.
      description: |
        The format is chosen by `format`, else by the first supported type in `Accept`
        (`model/obj`, `application/ply`, `application/json`), else JSON. Only the spaces the
        material's sampling covers have a boundary (see the material's `links`); asking for
        another answers 404 `not_sampled` at once, whatever the material's status.
      operationId: getBoundary
      parameters:
        - name: format
          in: query
          required: false
          schema: { type: string, enum: [obj, ply, json] }
        - name: Accept
          in: header
          required: false
          description: Media ranges; an Accept that admits none of the three types (nor a wildcard) answers 406.
          schema:
            type: string
            pattern: '(^|,) *(model/obj|text/plain|application/ply|model/ply|text/x-ply|application/json|application/\*|\*/\*) *(;|,|$)'
      responses:
        "200":
          description: The watertight, outward-oriented boundary mesh.
          content:
            model/obj:
              schema: { type: string }
            application/ply:
              schema: { type: string }
            application/json:
              schema: { $ref: "#/components/schemas/Mesh" }
        "400": { $ref: "#/components/responses/BadParameter" }
        "404": { $ref: "#/components/responses/BoundaryNotFound" }
        "406": { $ref: "#/components/responses/NotAcceptable" }
        "409": { $ref: "#/components/responses/Conflict" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials/{id}/limits:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: Directional limits (uniaxial stretch/compression, Cauchy-like range, curvature limits).
      operationId: getLimits
      responses:
        "200":
          description: The limits as computed by the pipeline.
          content:
            application/json:
              schema: { type: object }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials/{id}/limits.svg:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: Polar plots of the limits.
      operationId: getLimitsPlot
      responses:
        "200":
          description: An SVG image.
          content:
            image/svg+xml:
              schema: { type: string }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/simulations:
    post:
      summary: Run a macro-scale shell scenario over a characterized material's boundaries.
      description: |
        The body is a scenario as `dim simulate` takes it, except that the material is a stored,
        characterized one: `"material": {"stored": {"id": "<material id>"}}`, and the sheet is a
        generated `disk` or `rectangle` (the service reads no files). Every problem with the
        numbers is listed in `error.details` (sizes, Poisson's ratio, time step, at most 250,000
        nodes, at most 5,000,000 stored node-frames for dynamics). An identical scenario
        submitted before returns the existing simulation with 200.
      operationId: submitSimulation
      security: [{ bearer: [] }, {}]
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/Scenario" }
      responses:
        "202":
          description: Accepted; a worker runs it.
          headers:
            Location: { $ref: "#/components/headers/SimulationLocation" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Simulation" }
        "200":
          description: The same scenario was submitted before; this is that simulation.
          headers:
            Location: { $ref: "#/components/headers/SimulationLocation" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Simulation" }
        "400": { $ref: "#/components/responses/MalformedJson" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "409": { $ref: "#/components/responses/Conflict" }
        "413": { $ref: "#/components/responses/TooLarge" }
        "415": { $ref: "#/components/responses/UnsupportedMediaType" }
        "422": { $ref: "#/components/responses/Invalid" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
    get:
      summary: List simulations, newest first.
      operationId: listSimulations
      parameters:
        - name: limit
          in: query
          required: false
          schema: { type: integer, minimum: 1, maximum: 1000, default: 100 }
      responses:
        "200":
          description: The simulations.
          content:
            application/json:
              schema:
                type: object
                required: [simulations]
                properties:
                  simulations:
                    type: array
                    items: { $ref: "#/components/schemas/Simulation" }
        "400": { $ref: "#/components/responses/BadParameter" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/simulations/{id}:
    parameters:
      - $ref: "#/components/parameters/SimulationId"
    get:
      summary: A simulation's status, its figures once done, and its files.
      operationId: getSimulation
      responses:
        "200":
          description: The simulation.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Simulation" }
        "404": { $ref: "#/components/responses/NotFound" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/simulations/{id}/files/{name}:
    parameters:
      - $ref: "#/components/parameters/SimulationId"
      - name: name
        in: path
        required: true
        description: "`final.obj` (the equilibrium or last frame), `frame_NNNN.obj` of a dynamic run, or `limit_closeness.json`."
        schema: { type: string }
    get:
      summary: A deformed sheet as OBJ (metres, world frame), or its closeness to the limits.
      description: |
        `limit_closeness.json` is `{"stretch": [...], "bend": [...]}`, one number per triangle of
        the final state: `1 − d / d_rest`, where `d` is the normalized signed distance of the
        triangle's strain (curvature) point to the material's boundary mesh (negative inside)
        and `d_rest` that of the rest state. 0 at rest, 1 on the boundary, above 1 outside,
        below 0 deeper inside than at rest; `null` where the rest state is not strictly inside.
      operationId: getSimulationFile
      responses:
        "200":
          description: The mesh, or the closeness.
          content:
            model/obj:
              schema: { type: string }
            application/json:
              schema:
                type: object
                required: [stretch, bend]
                properties:
                  stretch: { type: array, items: { type: [number, "null"] } }
                  bend: { type: array, items: { type: [number, "null"] } }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }
        "500": { $ref: "#/components/responses/Internal" }
        "503": { $ref: "#/components/responses/Unavailable" }
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required on POST and DELETE when the server has DIM_API_TOKEN set.
  headers:
    SimulationLocation:
      description: 'The simulation''s status URL, `/v1/simulations/{id}`.'
      schema: { type: string }
    Location:
      description: 'The material''s status URL, `/v1/materials/{id}`.'
      schema: { type: string }
  parameters:
    SimulationId:
      name: id
      in: path
      required: true
      description: The simulation id (32 hex digits, derived from the canonical scenario).
      schema: { type: string }
    Id:
      name: id
      in: path
      required: true
      description: The material id (32 hex digits, derived from the canonical spec and sampling).
      schema: { type: string }
  schemas:
    Submission:
      type: object
      required: [spec]
      additionalProperties: false
      properties:
        spec: { $ref: "#/components/schemas/MaterialSpec" }
        sampling: { $ref: "#/components/schemas/Sampling" }
    MaterialSpec:
      type: object
      description: |
        The material spec, as `dim validate` takes it (see `examples/`): element shapes by name
        and a periodic cell of instances, lengths in mm. Validation bounds its work: at most 64
        element shapes, 64 parts and 100,000 vertices per element (polyline samples count) and
        200,000 vertices per cell (every instance counts), 100,000 triangles and 4,096 segments,
        sizes from 0.001 mm to 1,000 mm, names up to 200 characters and descriptions up to
        10,000; beyond them 422 `invalid_input` names the field.
      required: [name, elements, cell]
      additionalProperties: false
      properties:
        name: { type: string, minLength: 1, maxLength: 200 }
        units: { type: string, enum: [mm], default: mm }
        description: { type: string, maxLength: 10000 }
        elements:
          type: object
          minProperties: 1
          maxProperties: 64
          additionalProperties:
            type: object
            required: [type]
            properties:
              type: { type: string, enum: [torus, tube, hex_plate, composite, mesh] }
        cell:
          type: object
          required: [lattice, instances]
          additionalProperties: false
          properties:
            lattice:
              type: array
              minItems: 2
              maxItems: 2
              items: { type: array, minItems: 2, maxItems: 2, items: { type: number } }
            instances:
              type: array
              minItems: 1
              maxItems: 64
              items:
                type: object
                required: [element]
                additionalProperties: false
                properties:
                  element: { type: string }
                  position: { type: array, minItems: 3, maxItems: 3, items: { type: number } }
                  rotation:
                    type: object
                    required: [axis, degrees]
                    additionalProperties: false
                    properties:
                      axis: { type: array, minItems: 3, maxItems: 3, items: { type: number } }
                      degrees: { type: number }
    Sampling:
      type: object
      description: 'The sampling resolution; pipeline defaults for what is omitted. `spaces` is canonical once stored: no repeats, `stretch` before `bend`.'
      additionalProperties: false
      properties:
        directions: { type: integer, minimum: 3, maximum: 180, default: 12 }
        levels: { type: integer, minimum: 0, maximum: 20, default: 3 }
        spaces:
          type: array
          minItems: 1
          items: { type: string, enum: [stretch, bend] }
          default: [stretch, bend]
    Progress:
      type: object
      required: [total, queued, running, done, failed]
      description: Probe counts; later stages are planned (and counted) when earlier ones finish.
      properties:
        total: { type: integer, minimum: 0 }
        queued: { type: integer, minimum: 0 }
        running: { type: integer, minimum: 0 }
        done: { type: integer, minimum: 0 }
        failed: { type: integer, minimum: 0, description: "Probes that failed after their last retry." }
    Material:
      type: object
      required: [id, name, status, stage, progress, error, sampling, probe_errors, created_at, updated_at, links]
      properties:
        id: { type: string }
        name: { type: [string, "null"], description: "The spec's `name`, when it has one." }
        status: { type: string, enum: [queued, running, done, failed, cancelled] }
        stage: { type: integer, minimum: 0 }
        progress: { $ref: "#/components/schemas/Progress" }
        error: { type: [string, "null"], description: "Why planning or finishing failed." }
        sampling:
          type: object
          description: 'The canonical sampling it was submitted with (defaults filled in), e.g. `{"directions": 12, "levels": 3, "spaces": ["stretch"]}`.'
        probe_errors:
          type: array
          description: The first 20 failed probes (empty in listings).
          items:
            type: object
            required: [job, error]
            properties:
              job: { description: "The probe job." }
              error: { type: string }
        created_at: { type: integer, description: "Milliseconds since the Unix epoch." }
        updated_at: { type: integer, description: "Milliseconds since the Unix epoch." }
        links:
          type: object
          description: URLs of the material's results. `stretch` and `bend` appear only for the spaces its sampling covers.
          required: [self, limits, limits_svg]
          properties:
            self: { type: string }
            stretch: { type: string, description: "Its in-plane boundary; absent when stretch was not sampled." }
            bend: { type: string, description: "Its bending boundary; absent when bend was not sampled." }
            limits: { type: string }
            limits_svg: { type: string }
    Scenario:
      type: object
      required: [sheet, material, solve]
      additionalProperties: false
      description: 'SI units (m, N, kg/m³, s, degrees). Fields as in `examples/scenarios/README.md`.'
      properties:
        sheet:
          description: '`{"disk": {"radius", "rings"}}` or `{"rectangle": {"width", "height", "nx", "ny"}}`.'
          type: object
          minProperties: 1
          maxProperties: 1
          additionalProperties: false
          properties:
            disk: { type: object }
            rectangle: { type: object }
        material:
          type: object
          required: [stored]
          properties:
            stored:
              type: object
              required: [id]
              properties:
                id: { type: string, description: "A material whose status is done." }
        frame_angle_deg: { type: number, default: 0 }
        regularizer:
          type: object
          properties:
            young: { type: number, default: 1250 }
            poisson: { type: number, default: 0.4 }
            density: { type: number, default: 250 }
            thickness: { type: number, default: 0.002 }
            penalty_stiffness: { type: number, default: 1.0e7 }
        gravity:
          description: Gravitational acceleration (m/s², world frame); null or absent for none.
          type: [array, "null"]
          items: { type: number }
          minItems: 3
          maxItems: 3
        point_loads:
          type: array
          items:
            type: object
            required: [position, force]
            properties:
              position: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
              force: { type: array, items: { type: number }, minItems: 3, maxItems: 3 }
        clamps:
          type: array
          items: { description: '`"boundary"`, `{"nodes": {"indices"}}` or `{"half_plane": {"normal", "offset"}}`.' }
        upside_down: { type: boolean, default: false }
        limit_distance:
          description: '`"mesh"` (signed distance to the boundary meshes, the default) or `{"spline": {"cells"}}` (a C² spline of it, 8–96 cells; see `examples/scenarios/README.md`).'
          default: mesh
          oneOf:
            - { type: string, enum: [mesh] }
            - type: object
              required: [spline]
              additionalProperties: false
              properties:
                spline:
                  type: object
                  required: [cells]
                  additionalProperties: false
                  properties:
                    cells: { type: integer, minimum: 8, maximum: 96 }
        solve:
          description: '`{"static": {"max_iterations"}}` or `{"dynamic": {"time_step", "steps", "max_iterations"}}`; `max_iterations` bounds each Newton solve, i.e. each penalty-continuation stage of a static solve or of a time step.'
          type: object
          minProperties: 1
          maxProperties: 1
          additionalProperties: false
          properties:
            static: { type: object }
            dynamic: { type: object }
    Simulation:
      type: object
      required: [id, material_id, status, attempts, error, scenario, report, files, created_at, updated_at, links]
      properties:
        id: { type: string }
        material_id: { type: string }
        status: { type: string, enum: [queued, running, done, failed] }
        attempts: { type: integer, minimum: 0 }
        error: { type: [string, "null"], description: "The last attempt's error; the reason once failed." }
        scenario: { $ref: "#/components/schemas/Scenario" }
        report:
          type: [object, "null"]
          description: Once done.
          properties:
            iterations: { type: integer }
            coarse_iterations: { type: integer, description: "Factorizations on coarser generated sheets that started the first continuation stage (static solves of 1,000 nodes or more)." }
            converged: { type: boolean }
            seconds: { type: number }
            max_stretch_violation: { type: number, description: "Largest per-triangle distance outside the stretch boundary over its bounding-box diagonal." }
            max_bend_violation: { type: number }
            energy: { type: number, description: "Final objective (J)." }
            nodes: { type: integer }
            triangles: { type: integer }
            spline_departure:
              type: [object, "null"]
              description: With the spline limit distance, its largest departure from each boundary mesh's distance over that boundary's diagonal.
              properties:
                stretch: { type: number }
                bend: { type: number }
            frames: { type: integer }
        files: { type: array, items: { type: string } }
        created_at: { type: integer, description: "Milliseconds since the Unix epoch." }
        updated_at: { type: integer, description: "Milliseconds since the Unix epoch." }
        links:
          type: object
          properties:
            self: { type: string }
            material: { type: string }
            files: { type: object, additionalProperties: { type: string } }
    Mesh:
      type: object
      required: [vertices, triangles]
      properties:
        vertices:
          type: array
          items: { type: array, items: { type: number }, minItems: 3, maxItems: 3 }
        triangles:
          type: array
          description: Zero-based vertex indices, counter-clockwise seen from outside.
          items: { type: array, items: { type: integer, minimum: 0 }, minItems: 3, maxItems: 3 }
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, field]
          properties:
            code: { type: string, description: "A stable machine-readable word." }
            message: { type: string }
            field: { type: [string, "null"], description: "The offending JSON path, parameter or header." }
            details:
              type: array
              description: Every problem, when validation found several.
              items:
                type: object
                required: [field, message]
                properties:
                  field: { type: string }
                  message: { type: string }
  responses:
    MalformedJson:
      description: "`malformed_json`: the body is not JSON (syntax error, NaN, truncated, not UTF-8); `unreadable_body`: it could not be read."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    BadParameter:
      description: "`invalid_parameter` or `unknown_parameter`: a query or path parameter is wrong."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Unauthorized:
      description: "`unauthorized`: missing or wrong bearer token."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    NotFound:
      description: "`not_found`: unknown material or simulation id, file (or route)."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    BoundaryNotFound:
      description: "`not_found`: no material with this id; `not_sampled` (field `space`): the material's sampling does not cover this space, so it never has this boundary (submit it again with a sampling that does)."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    NotAcceptable:
      description: "`not_acceptable`: Accept names no supported mesh format."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Conflict:
      description: "`not_ready` (results exist once the material or simulation is done; a simulation needs a done material) or `finished` (it finished while being cancelled: delete it again to remove it)."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    TooLarge:
      description: "`body_too_large`: the body exceeds 8 MiB."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    UnsupportedMediaType:
      description: "`unsupported_media_type`: the body is not sent as application/json."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Invalid:
      description: "`wrong_type` (JSON of the wrong shape) or `invalid_input` (the pipeline rejected the spec or sampling: negative sizes, interpenetrating rest state, …); `field` names the first problem."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Internal:
      description: "`internal`: a fault of the server (its database or stored data); the message stays generic and the cause is in the server log."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Unavailable:
      description: "`busy`: the database did not answer in time, or (submissions) every validation slot stayed taken past the wait; retry shortly."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
