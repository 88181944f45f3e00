openapi: 3.1.0
info:
  title: dim characterization service
  version: 0.1.0
  description: |
    Submit a discrete interlocking material, follow the characterization (thousands of
    native-scale probes run by workers through a job queue), and fetch its strain-space
    boundary meshes and directional limits.

    Errors are always JSON `{"error": {"code", "message", "field"}}` with a 4xx status for
    client mistakes. Request bodies are limited to 8 MiB (413 `body_too_large` beyond).
    When the server has `DIM_API_TOKEN` set, POST and DELETE need `Authorization: Bearer <token>`.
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
        "503": { $ref: "#/components/responses/Unavailable" }
  /v1/materials:
    post:
      summary: Submit a material for characterization.
      description: |
        The spec and sampling are validated by the physics pipeline; every problem is listed in
        `error.details`. An identical spec and sampling submitted before returns the existing
        material with 200 instead of 202.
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
    delete:
      summary: Cancel a material.
      description: Its queued jobs are removed; running ones are abandoned (their results are refused).
      operationId: cancelMaterial
      security: [{ bearer: [] }, {}]
      responses:
        "200":
          description: Cancelled (now or before).
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Material" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409": { $ref: "#/components/responses/Conflict" }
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
        (`model/obj`, `application/ply`, `application/json`), else JSON.
      operationId: getBoundary
      parameters:
        - name: format
          in: query
          required: false
          schema: { type: string, enum: [obj, ply, json] }
        - name: Accept
          in: header
          required: false
          schema: { type: string }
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
        "404": { $ref: "#/components/responses/NotFound" }
        "406": { $ref: "#/components/responses/NotAcceptable" }
        "409": { $ref: "#/components/responses/Conflict" }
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
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required on POST and DELETE when the server has DIM_API_TOKEN set.
  headers:
    Location:
      description: 'The material''s status URL, `/v1/materials/{id}`.'
      schema: { type: string }
  parameters:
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
        spec:
          type: object
          description: 'The material spec, as `dim validate` takes it.'
        sampling:
          type: object
          description: 'The sampling resolution (e.g. `{"directions": 16, "levels": 4}`); pipeline defaults when omitted.'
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
      required: [id, status, stage, progress, error, probe_errors, created_at, updated_at, links]
      properties:
        id: { type: string }
        status: { type: string, enum: [queued, running, done, failed, cancelled] }
        stage: { type: integer, minimum: 0 }
        progress: { $ref: "#/components/schemas/Progress" }
        error: { type: [string, "null"], description: "Why planning or finishing failed." }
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
          properties:
            self: { type: string }
            stretch: { type: string }
            bend: { type: string }
            limits: { type: string }
            limits_svg: { type: string }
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
      description: "`malformed_json`: the body is not JSON (syntax error, NaN, truncated)."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    BadParameter:
      description: "`invalid_parameter` or `unknown_parameter`: a query or path parameter is wrong."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Unauthorized:
      description: "`unauthorized`: missing or wrong bearer token."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    NotFound:
      description: "`not_found`: unknown material id (or route)."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    NotAcceptable:
      description: "`not_acceptable`: Accept names no supported mesh format."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
    Conflict:
      description: "`not_ready` (results exist once the material is done) or `finished` (cannot cancel)."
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
    Unavailable:
      description: "`busy`: the database did not answer in time."
      content: { application/json: { schema: { $ref: "#/components/schemas/Error" } } }
