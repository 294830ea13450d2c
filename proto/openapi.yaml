openapi: 3.0.3
info:
  title: Sky-GVINS localization service API
  version: 1.0.0
  description: |
    JSON API of skygvins-server: pose, satellite visibility (LOS/NLOS from the sky mask) and health
    of every robot the server runs an estimator for.

    Authentication: every path except /livez, /readyz and POST /v1/session needs the bearer token
    (`Authorization: Bearer <token>`). Browsers, whose EventSource cannot send that header, call
    POST /v1/session once with the token in a JSON body and receive an HttpOnly, SameSite=Strict
    cookie `skygvins_session` (a random session id, never the token) that the server accepts
    instead of the header on every authenticated path, including /v1/stream.

    Every response carries `Cache-Control: no-store` and `X-Content-Type-Options: nosniff`.
    Errors are JSON `{"error": {"code", "message"}}` and never contain internals. Requests are rate
    limited per client address (429 with Retry-After); bodies over http.max_body_bytes get 413.
    Numbers that are not finite are encoded as null.
servers:
  - url: http://127.0.0.1:8080
security:
  - bearerAuth: []
  - cookieAuth: []
paths:
  /livez:
    get:
      summary: Liveness probe (no token)
      security: []
      responses:
        "200": {description: alive, content: {application/json: {schema: {$ref: "#/components/schemas/Probe"}}}}
  /readyz:
    get:
      summary: Readiness probe (no token)
      security: []
      responses:
        "200": {description: ready, content: {application/json: {schema: {$ref: "#/components/schemas/Probe"}}}}
        "503": {$ref: "#/components/responses/Error"}
  /metrics:
    get:
      summary: Prometheus metrics (text exposition format 0.0.4)
      responses:
        "200": {description: metrics, content: {text/plain: {schema: {type: string}}}}
        "401": {$ref: "#/components/responses/Error"}
  /v1/session:
    post:
      summary: Exchange the token for a browser session cookie
      security: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [token]
              properties:
                token: {type: string}
      responses:
        "200":
          description: session created; Set-Cookie skygvins_session=<id>; HttpOnly; SameSite=Strict; Path=/
          content:
            application/json:
              schema:
                type: object
                required: [expires_in_s]
                properties:
                  expires_in_s: {type: integer}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
    delete:
      summary: End the browser session (clears the cookie)
      responses:
        "200": {description: ended, content: {application/json: {schema: {type: object}}}}
  /v1/robots:
    get:
      summary: Robots the server knows (they appear when they first publish)
      responses:
        "200": {description: robots, content: {application/json: {schema: {$ref: "#/components/schemas/RobotList"}}}}
        "401": {$ref: "#/components/responses/Error"}
        "429": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot_id}/pose:
    parameters: [{$ref: "#/components/parameters/RobotId"}]
    get:
      summary: Latest pose estimate
      responses:
        "200": {description: pose, content: {application/json: {schema: {$ref: "#/components/schemas/Pose"}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot_id}/satellites:
    parameters: [{$ref: "#/components/parameters/RobotId"}]
    get:
      summary: Satellites of the latest GNSS epoch with sky verdicts
      responses:
        "200": {description: satellites, content: {application/json: {schema: {$ref: "#/components/schemas/SatelliteList"}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot_id}/groundtruth:
    parameters: [{$ref: "#/components/parameters/RobotId"}]
    get:
      summary: Ground truth the robot's replay published (replayed datasets only; never used by the estimator)
      description: |
        Body positions in ECEF, oldest first, at most ~10 Hz, the newest 6000 kept by the server.
        `since_ns` returns only the points after that time (increments for a live view). 404
        `NO_GROUND_TRUTH` when the robot has published none (a real robot never does).
      parameters:
        - name: since_ns
          in: query
          required: false
          schema: {type: integer, minimum: 0}
      responses:
        "200": {description: ground truth, content: {application/json: {schema: {$ref: "#/components/schemas/GroundTruth"}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot_id}/sky.png:
    parameters: [{$ref: "#/components/parameters/RobotId"}]
    get:
      summary: Latest sky image with the non-sky mask tinted and satellites drawn (LOS green, NLOS red)
      responses:
        "200": {description: PNG image, content: {image/png: {schema: {type: string, format: binary}}}}
        "401": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot_id}/health:
    parameters: [{$ref: "#/components/parameters/RobotId"}]
    get:
      summary: Health of one robot (per component OK/WARN/ERROR/STALE)
      responses:
        "200": {description: health, content: {application/json: {schema: {$ref: "#/components/schemas/RobotHealth"}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/health:
    get:
      summary: Service health (server components and every robot)
      responses:
        "200": {description: health, content: {application/json: {schema: {$ref: "#/components/schemas/ServiceHealth"}}}}
        "401": {$ref: "#/components/responses/Error"}
  /v1/stream:
    get:
      summary: Server-Sent Events of poses and health
      description: |
        `event: pose` with a Pose as data (one per estimate), `event: health` with a RobotHealth
        (about once a second per robot) and, when asked for with `events`, `event: satellites`
        with a SatelliteList (one per GNSS epoch, again if that epoch's list changes). Comment
        lines (`: ping`) at least every http.sse_heartbeat_s. At most http.max_sse_clients
        streams at once (429 beyond).
      parameters:
        - name: robot
          in: query
          required: false
          schema: {$ref: "#/components/schemas/RobotIdString"}
        - name: events
          in: query
          required: false
          description: comma-separated event kinds to receive (default `pose,health`); unknown kinds are a 400
          schema: {type: string, pattern: "^(pose|health|satellites)(,(pose|health|satellites))*$", default: "pose,health"}
      responses:
        "200": {description: event stream, content: {text/event-stream: {schema: {type: string}}}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "429": {$ref: "#/components/responses/Error"}
components:
  securitySchemes:
    bearerAuth: {type: http, scheme: bearer}
    cookieAuth: {type: apiKey, in: cookie, name: skygvins_session}
  parameters:
    RobotId:
      name: robot_id
      in: path
      required: true
      schema: {$ref: "#/components/schemas/RobotIdString"}
  responses:
    Error:
      description: error
      content: {application/json: {schema: {$ref: "#/components/schemas/Error"}}}
  schemas:
    RobotIdString: {type: string, pattern: "^[A-Za-z0-9_.-]{1,64}$"}
    Level: {type: string, enum: [OK, WARN, ERROR, STALE]}
    State: {type: string, enum: [INITIALIZING, VIO, GNSS_VIO, DEGRADED, LOST]}
    Number: {type: number, nullable: true}
    Vec3: {type: array, minItems: 3, maxItems: 3, items: {$ref: "#/components/schemas/Number"}}
    Probe:
      type: object
      required: [status]
      properties:
        status: {type: string, enum: [alive, ready]}
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message]
          properties:
            code:
              type: string
              enum: [BAD_REQUEST, INVALID_ROBOT_ID, UNAUTHORIZED, NOT_FOUND, ROBOT_NOT_FOUND, NO_SKY_IMAGE,
                     METHOD_NOT_ALLOWED, PAYLOAD_TOO_LARGE, URI_TOO_LONG, UNSUPPORTED_MEDIA_TYPE, RATE_LIMITED,
                     TOO_MANY_STREAMS, HEADERS_TOO_LARGE, RANGE_NOT_SATISFIABLE, NOT_READY, INTERNAL, ERROR]
            message: {type: string}
    RobotSummary:
      type: object
      required: [robot_id, state, level, t_ns, last_seen_s]
      properties:
        robot_id: {$ref: "#/components/schemas/RobotIdString"}
        state: {$ref: "#/components/schemas/State"}
        level: {$ref: "#/components/schemas/Level"}
        t_ns: {type: integer, description: sensor time of the latest estimate (0 none)}
        last_seen_s: {$ref: "#/components/schemas/Number"}
    RobotList:
      type: object
      required: [robots]
      properties:
        robots: {type: array, items: {$ref: "#/components/schemas/RobotSummary"}}
    Pose:
      type: object
      required: [robot_id, t_ns, age_s, state, valid, global, frame, lla, p_ecef_m, p_enu_m, anchor_lla, q_enu_body,
                 v_enu_mps, covariance]
      properties:
        robot_id: {$ref: "#/components/schemas/RobotIdString"}
        t_ns: {type: integer, description: sensor time of the estimate, int64 ns (GPST for GNSS-timed robots)}
        age_s: {type: number, minimum: 0, description: seconds since the server produced the estimate}
        state: {$ref: "#/components/schemas/State"}
        valid: {type: boolean, description: false when the pose must not be trusted}
        global: {type: boolean, description: true when anchored in ECEF (lla, p_ecef_m meaningful)}
        frame: {type: string, enum: [enu, local], description: "enu: p/q/v in ENU of anchor_lla; local: estimator world frame"}
        lla:
          type: object
          required: [lat_deg, lon_deg, height_m]
          properties:
            lat_deg: {$ref: "#/components/schemas/Number"}
            lon_deg: {$ref: "#/components/schemas/Number"}
            height_m: {$ref: "#/components/schemas/Number"}
        p_ecef_m: {$ref: "#/components/schemas/Vec3"}
        p_enu_m: {$ref: "#/components/schemas/Vec3"}
        anchor_lla: {$ref: "#/components/schemas/Vec3"}
        q_enu_body: {type: array, minItems: 4, maxItems: 4, items: {$ref: "#/components/schemas/Number"},
                     description: "Hamilton quaternion x, y, z, w rotating body to the frame above"}
        v_enu_mps: {$ref: "#/components/schemas/Vec3"}
        covariance: {type: array, minItems: 36, maxItems: 36, items: {$ref: "#/components/schemas/Number"},
                     description: "6x6 row-major over position (m) and rotation (rad)"}
    Satellite:
      type: object
      required: [sat, system, prn, az_deg, el_deg, in_image, u_px, v_px, verdict, reason, detail, used, cn0_dbhz, residual_m]
      properties:
        sat: {type: string, pattern: "^[GRECJS][0-9]{2,3}$"}
        system: {type: string, enum: [GPS, GLONASS, GALILEO, BEIDOU, QZSS, SBAS]}
        prn: {type: integer, minimum: 1}
        az_deg: {$ref: "#/components/schemas/Number"}
        el_deg: {$ref: "#/components/schemas/Number"}
        in_image: {type: boolean}
        u_px: {$ref: "#/components/schemas/Number"}
        v_px: {$ref: "#/components/schemas/Number"}
        verdict: {type: string, enum: [LOS, NLOS, UNKNOWN]}
        reason: {type: string, description: "machine-readable use reason: USED, NLOS, LOW_ELEVATION, FDE_EXCLUDED, INNOVATION_EXCLUDED, ..."}
        detail: {type: string}
        used: {type: boolean}
        cn0_dbhz: {$ref: "#/components/schemas/Number"}
        residual_m: {$ref: "#/components/schemas/Number"}
    SatelliteList:
      type: object
      required: [robot_id, t_ns, mask_valid, mask_reason, satellites]
      properties:
        robot_id: {$ref: "#/components/schemas/RobotIdString"}
        t_ns: {type: integer}
        mask_valid: {type: boolean}
        mask_reason: {type: string}
        satellites: {type: array, items: {$ref: "#/components/schemas/Satellite"}}
    GroundTruth:
      type: object
      required: [robot_id, points]
      properties:
        robot_id: {$ref: "#/components/schemas/RobotIdString"}
        points:
          type: array
          items:
            type: object
            required: [t_ns, p_ecef_m]
            properties:
              t_ns: {type: integer}
              p_ecef_m: {$ref: "#/components/schemas/Vec3"}
    HealthComponent:
      type: object
      required: [name, level, message, values]
      properties:
        name: {type: string}
        level: {$ref: "#/components/schemas/Level"}
        message: {type: string}
        values: {type: object, additionalProperties: {$ref: "#/components/schemas/Number"}}
    RobotHealth:
      type: object
      required: [robot_id, level, state, waiting_for, components]
      properties:
        robot_id: {$ref: "#/components/schemas/RobotIdString"}
        level: {$ref: "#/components/schemas/Level"}
        state: {$ref: "#/components/schemas/State"}
        waiting_for: {type: string}
        components: {type: array, items: {$ref: "#/components/schemas/HealthComponent"}}
    ServiceHealth:
      type: object
      required: [level, uptime_s, components, robots]
      properties:
        level: {$ref: "#/components/schemas/Level"}
        uptime_s: {type: number}
        components: {type: array, items: {$ref: "#/components/schemas/HealthComponent"}}
        robots: {type: array, items: {$ref: "#/components/schemas/RobotHealth"}}
