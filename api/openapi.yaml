openapi: 3.0.3
info:
  title: strapgrav processing service
  version: 0.1.0
  description: |
    Upload raw strapdown IMU and GNSS recordings of survey flights, queue
    processing jobs, poll their progress and download gravity products.

    Every `/v1` route needs `Authorization: Bearer TOKEN`. Tokens are made
    with `strapgrav token create --role ROLE [--org ORG]` (or `POST /v1/tokens`
    by an admin; both give the token's id) and revoked with
    `strapgrav token revoke ID` (or `DELETE /v1/tokens/{tid}` by an admin).
    They carry a role — `viewer` reads, `crew` also uploads and
    processes, `admin` does everything — and an organization. Campaigns belong
    to the organization of the token that created them; only admins see other
    organizations' data (others get 404 for it).

    Errors are `{"error":{"code":..,"message":..[,"field":..]}}` with a 4xx/5xx
    status; `field` names the offending request field (JSON path) when there
    is one. Unknown JSON fields are errors (400), and so are a key given twice
    in one object, a string or key holding NUL (`\u0000`) and a number beyond
    the range of a double (`1e999`), each naming its field (`imu.serial`,
    `lever_arm_m[1]`). Names, IMU models and serials, organizations and
    labels are at most 200 bytes (400 naming the field). Messages quote
    request bytes that are not UTF-8 as U+FFFD.

    **Database faults** are answered in the service's own words, never with
    the database's text: 503 `unavailable` ("database unavailable; try again
    shortly") with `Retry-After: 1` while PostgreSQL is down or restarting
    (the service reconnects by itself; the embedded server is restarted),
    409 for a conflict (two uploads of one file at once), 500 for anything
    else. A client retries a 503 after the `Retry-After` seconds.

    **Uploads** (`PUT /v1/flights/{fid}/imu|gnss`) stream the raw file into the
    database in 1 MiB chunks; the whole file is never held in memory. Send
    `Content-Length`; `Expect: 100-continue` is answered only after the route,
    the token, the flight and the size were checked, so a refused upload (401,
    403, 404, 409, 411, 413) costs no body transfer.
    - Whole file: no range; `Content-Length` is the file size. This starts a
      new upload (an earlier unfinished one is discarded).
    - Resume after a broken connection: `GET` the same path; `partial.received_bytes`
      is where to continue. Send the rest with
      `Content-Range: bytes START-END/TOTAL` (START = received_bytes, TOTAL = the
      size declared when the upload began) or with the query `?offset=START`.
      A wrong START gives 409 `offset_mismatch`, its message naming the byte
      to resume at; so does START 0 (`bytes 0-…`, `?offset=0`) while a partial
      upload with bytes stored exists: only a body without range or offset
      starts the file again. A piece that does not reach
      the end gives 202 with the new `received_bytes` (header `Upload-Offset`).
    - When the last byte is in, the file is checked by the engine's readers:
      a file that does not parse is deleted whole and refused with 422
      `invalid_file` and the reader's message. A file identical (SHA-256) to
      the stored one is a no-op (200, `unchanged: true`); otherwise it
      replaces the stored file (201).
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []

paths:
  /healthz:
    get:
      summary: liveness and database check
      security: []
      responses:
        "200":
          description: service and database are up
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "503":
          description: database unreachable
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}

  /:
    get:
      summary: the dashboard (HTML; sign-in through the URL fragment)
      description: >-
        No token: the page carries no data. It reads
        `#token=TOKEN&campaign=CID[&flight=FID]` from the URL fragment (never
        sent to a server) and calls the /v1 routes with `Authorization:
        Bearer`. `Cache-Control: no-cache` with a strong ETag (304 on
        `If-None-Match`), and a Content-Security-Policy allowing only the
        service's own scripts, styles and API.
      security: []
      responses:
        "200":
          description: index.html
          content:
            text/html:
              schema: {type: string}
        "304":
          description: the client's copy (If-None-Match) is current

  /static/{bundle}/{file}:
    parameters:
      - name: bundle
        in: path
        required: true
        description: the bundle id that index.html names (a hash of every file; new with any change)
        schema: {type: string}
      - name: file
        in: path
        required: true
        schema: {type: string}
    get:
      summary: a script, style or library of the dashboard
      description: >-
        Embedded into the binary at build time. Under the current bundle id:
        `Cache-Control: public, max-age=31536000, immutable`; under another
        (a page open across an upgrade) the current file with `no-cache`.
        Strong ETag and 304 as for `/`.
      security: []
      responses:
        "200":
          description: the file (text/javascript, text/css)
          content:
            text/javascript:
              schema: {type: string}
            text/css:
              schema: {type: string}
        "304":
          description: the client's copy (If-None-Match) is current
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/tokens:
    post:
      summary: create a token (admin)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/TokenRequest"}
      responses:
        "201":
          description: the token secret, shown once
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TokenCreated"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
    get:
      summary: list every token, revoked ones included (admin; never the secrets)
      responses:
        "200":
          description: the tokens by id
          content:
            application/json:
              schema:
                type: object
                properties:
                  tokens:
                    type: array
                    items: {$ref: "#/components/schemas/TokenInfo"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}

  /v1/tokens/{tid}:
    delete:
      summary: revoke a token (admin)
      description: |
        `tid` is the `id` returned when the token was made (`POST /v1/tokens`,
        or printed by `strapgrav token create`). Any admin may revoke any
        token. This server refuses the token (401) from its next request on;
        other API servers on the same database, and every server after
        `strapgrav token revoke ID`, within their token cache time (5 s).
      parameters:
        - {name: tid, in: path, required: true, schema: {type: integer}}
      responses:
        "204":
          description: revoked
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/campaigns:
    post:
      summary: create a campaign
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/CampaignRequest"}
      responses:
        "201": {$ref: "#/components/responses/Created"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "413": {$ref: "#/components/responses/TooLarge"}
    get:
      summary: list the campaigns of the caller's organization
      responses:
        "200":
          description: campaigns (all organizations for admins)
          content:
            application/json:
              schema:
                type: object
                properties:
                  campaigns:
                    type: array
                    items: {$ref: "#/components/schemas/Campaign"}
        "401": {$ref: "#/components/responses/Unauthorized"}

  /v1/campaigns/{cid}:
    parameters:
      - $ref: "#/components/parameters/cid"
    get:
      summary: a campaign
      responses:
        "200":
          description: the campaign
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Campaign"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/campaigns/{cid}/flights:
    parameters:
      - $ref: "#/components/parameters/cid"
    post:
      summary: create a flight
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/FlightRequest"}
      responses:
        "201": {$ref: "#/components/responses/Created"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
    get:
      summary: list the flights of a campaign
      responses:
        "200":
          description: flights by date
          content:
            application/json:
              schema:
                type: object
                properties:
                  flights:
                    type: array
                    items: {$ref: "#/components/schemas/Flight"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/campaigns/{cid}/closures:
    parameters:
      - $ref: "#/components/parameters/cid"
    get:
      summary: closure table of a campaign, one row per flight
      responses:
        "200":
          description: >-
            per flight (by date): day of year, sensor temperature range, and the
            error of closure and drift of the flight's latest successful job
            without a calibration (closure_mgal) and of its latest successful
            job with a calibration, i.e. with the thermal correction
            (closure_thermal_mgal; null when no such job)
          content:
            application/json:
              schema:
                type: object
                properties:
                  campaign_id: {type: integer}
                  closures:
                    type: array
                    items: {$ref: "#/components/schemas/ClosureRow"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/campaigns/{cid}/crossovers:
    parameters:
      - $ref: "#/components/parameters/cid"
      - name: model
        in: query
        description: correction per line, bias or bias and drift (400 naming "model" otherwise)
        schema: {type: string, enum: [bias, bias-drift], default: bias}
    get:
      summary: crossovers of the campaign's lines and their least-squares adjustment
      description: >-
        Computed from each flight's latest successful job, as `strapgrav
        crossovers` computes them from product directories (the same engine
        pipeline; per line, mean datum, 3-sigma rejection). A flight is named
        by its id (the decimal text of the flight id, in flight_a/flight_b
        and adjustment.lines[].flight), as the command line names it by its
        product directory. Flights without a successful job are listed with
        skipped true, not an error; a campaign whose lines do not cross
        answers zero crossovers.
      responses:
        "200":
          description: crossovers.csv rows and adjustment.json (DESIGN.md) as JSON
          content:
            application/json:
              schema:
                type: object
                properties:
                  campaign_id: {type: integer}
                  model: {type: string, enum: [bias, bias-drift]}
                  flights:
                    type: array
                    items: {$ref: "#/components/schemas/CampaignFlight"}
                  lines: {type: integer, description: line pieces searched}
                  columns:
                    type: array
                    description: the columns of crossovers.csv, the keys of each crossover
                    items: {type: string}
                  crossovers:
                    type: array
                    items: {$ref: "#/components/schemas/Crossover"}
                  adjustment:
                    type: object
                    description: >-
                      adjustment.json: model, unit, datum, crossovers, used,
                      rejected, rms_before_mgal, rms_after_mgal,
                      single_line_before_mgal, single_line_after_mgal, sigma0,
                      lines [{flight, line, bias_mgal, drift_mgal_per_h,
                      sigma_mgal, t_mid_s, crossovers, connected}]
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/campaigns/{cid}/products:
    parameters:
      - $ref: "#/components/parameters/cid"
      - name: format
        in: query
        description: csv, Geosoft XYZ line data or GeoJSON (400 naming "format" otherwise)
        schema: {type: string, enum: [csv, xyz, geojson], default: csv}
      - name: adjusted
        in: query
        description: >-
          true: each row with the crossover adjustment of
          /v1/campaigns/{cid}/crossovers subtracted (δg_D − b − d·(t − t_mid),
          the bias σ added to sdgd_mgal); false: the products as processed
          (400 naming "adjusted" for any other value)
        schema: {type: boolean, default: false}
      - name: model
        in: query
        description: the adjustment's model when adjusted (400 naming "model" otherwise)
        schema: {type: string, enum: [bias, bias-drift], default: bias}
    get:
      summary: every flight's product of the campaign, streamed
      description: >-
        Each flight's latest successful job (flights without one are skipped,
        named in the XYZ header and the GeoJSON member), streamed one flight
        at a time with chunked transfer encoding. csv: gravity.csv's columns
        and a trailing column flight (the flight id); xyz: a campaign header,
        then per flight the Geosoft statements //flight ID and //date
        YYYY/MM/DD, its metadata comments and its LINE/TIE sections (line ids
        repeat across flights); geojson: one FeatureCollection of every
        flight's lines (properties.flight is the flight id) with the foreign
        member strapgrav (campaign, adjustment, each flight's metadata) after
        the features. A body without its last chunk was cut off by a
        server-side failure.
      responses:
        "200":
          description: the campaign's products
          content:
            text/csv:
              schema: {type: string}
            text/plain:
              schema: {type: string, description: Geosoft XYZ}
            application/geo+json:
              schema: {type: object}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}:
    parameters:
      - $ref: "#/components/parameters/fid"
    get:
      summary: a flight with its uploads and latest result
      responses:
        "200":
          description: the flight
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Flight"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}/imu:
    parameters:
      - $ref: "#/components/parameters/fid"
    put:
      summary: upload (or resume uploading) the raw IMU file (csv, binary, imr)
      parameters:
        - $ref: "#/components/parameters/offset"
        - $ref: "#/components/parameters/contentRange"
      requestBody:
        required: true
        content:
          application/octet-stream:
            schema: {type: string, format: binary}
      responses:
        "200": {$ref: "#/components/responses/UploadUnchanged"}
        "201": {$ref: "#/components/responses/UploadComplete"}
        "202": {$ref: "#/components/responses/UploadPartial"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "422": {$ref: "#/components/responses/InvalidFile"}
    get:
      summary: state of the IMU upload (size, SHA-256, resume offset)
      responses:
        "200":
          description: complete and partial upload
          content:
            application/json:
              schema: {$ref: "#/components/schemas/UploadStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}/gnss:
    parameters:
      - $ref: "#/components/parameters/fid"
    put:
      summary: upload (or resume uploading) the raw GNSS file
      parameters:
        - $ref: "#/components/parameters/offset"
        - $ref: "#/components/parameters/contentRange"
      requestBody:
        required: true
        content:
          application/octet-stream:
            schema: {type: string, format: binary}
      responses:
        "200": {$ref: "#/components/responses/UploadUnchanged"}
        "201": {$ref: "#/components/responses/UploadComplete"}
        "202": {$ref: "#/components/responses/UploadPartial"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "422": {$ref: "#/components/responses/InvalidFile"}
    get:
      summary: state of the GNSS upload (size, SHA-256, resume offset)
      responses:
        "200":
          description: complete and partial upload
          content:
            application/json:
              schema: {$ref: "#/components/schemas/UploadStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/calibrations:
    post:
      summary: store a calibration document
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/CalibrationRequest"}
      responses:
        "201": {$ref: "#/components/responses/Created"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}

  /v1/calibrations/{kid}:
    parameters:
      - name: kid
        in: path
        required: true
        schema: {type: integer}
    get:
      summary: a calibration document
      responses:
        "200":
          description: the calibration
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Calibration"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}/jobs:
    parameters:
      - $ref: "#/components/parameters/fid"
    post:
      summary: queue a processing job
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/JobRequest"}
      responses:
        "202":
          description: queued
          content:
            application/json:
              schema:
                type: object
                required: [job_id]
                properties:
                  job_id: {type: integer}
                  state: {type: string, enum: [queued]}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
    get:
      summary: the jobs of a flight, newest first
      responses:
        "200":
          description: jobs
          content:
            application/json:
              schema:
                type: object
                properties:
                  jobs:
                    type: array
                    items: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/jobs/{jid}:
    parameters:
      - $ref: "#/components/parameters/jid"
    get:
      summary: state and progress of a job
      description: >-
        Progress (stage and fraction) is written by the worker with each
        heartbeat; the answer may be up to 0.2 s older than the database row
        (serve caches it so that many pollers cost one query).
      responses:
        "200":
          description: the job
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/jobs/{jid}/events:
    parameters:
      - $ref: "#/components/parameters/jid"
    get:
      summary: the log of a job (claims, retries, rescues, cancel, result)
      responses:
        "200":
          description: events, oldest first
          content:
            application/json:
              schema:
                type: object
                properties:
                  job_id: {type: integer}
                  events:
                    type: array
                    items:
                      type: object
                      properties:
                        at: {type: string, format: date-time}
                        attempt: {type: integer}
                        kind: {type: string}
                        message: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/jobs/{jid}/cancel:
    parameters:
      - $ref: "#/components/parameters/jid"
    post:
      summary: cancel a job (a running job stops within about a second)
      responses:
        "202":
          description: cancel requested; state is cancelled for a queued job, running until the worker stopped
          content:
            application/json:
              schema:
                type: object
                properties:
                  job_id: {type: integer}
                  state: {type: string}
                  cancel_requested: {type: boolean}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409":
          description: the job has already finished (succeeded, failed or cancelled); code `job_finished`
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Error"}

  /v1/flights/{fid}/gravity:
    parameters:
      - $ref: "#/components/parameters/fid"
      - name: format
        in: query
        schema: {type: string, enum: [json, csv], default: json}
      - name: job
        in: query
        description: a successful job of this flight (default the latest); 404 otherwise
        schema: {type: integer}
    get:
      summary: the gravity product of the latest successful job
      description: >-
        Streamed from the database page by page with chunked transfer
        encoding (no Content-Length): the body is never held whole on the
        server. A body that ends without the last chunk was cut off by a
        server-side failure and must be fetched again.
      responses:
        "200":
          description: gravity.csv columns of DESIGN.md
          headers:
            X-Job-Id:
              description: the job whose result set is served
              schema: {type: integer}
          content:
            application/json:
              schema:
                type: object
                properties:
                  job_id: {type: integer}
                  columns:
                    type: array
                    items: {type: string}
                  rows:
                    type: array
                    items:
                      type: array
                      items: {nullable: true}
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}/closure:
    parameters:
      - $ref: "#/components/parameters/fid"
    get:
      summary: closure.json of the latest successful job
      responses:
        "200":
          description: the closure document of DESIGN.md
          content:
            application/json:
              schema: {type: object}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

  /v1/flights/{fid}/lines:
    parameters:
      - $ref: "#/components/parameters/fid"
    get:
      summary: lines.json of the latest successful job
      responses:
        "200":
          description: 'the lines document: {"lines": [{"id", "t_start", "t_end", "start", "end", "heading_deg", "length_km", "mean_h_m", "mean_dg_mgal": {"n", "e", "d"}, "rms_dg_mgal": {"n", "e", "d"}, "mean_sigma_mgal": {"n", "e", "d"}}]}'
          content:
            application/json:
              schema: {type: object}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/flights/{fid}/report:
    parameters:
      - $ref: "#/components/parameters/fid"
      - name: job
        in: query
        description: a successful job of this flight (default the latest); 404 otherwise
        schema: {type: integer}
    get:
      summary: report.html, the quality report of the latest successful job
      description: >-
        The page `strapgrav process --report` writes: one self-contained
        HTML document with inline SVG plots (track map, height and speed,
        sensor temperature, dgd per line with its sigma band, GNSS
        innovations with the rejected fixes, the parked periods with their
        estimates and the closure) and a header with the software, the
        inputs' SHA-256 and the warnings. It references nothing outside
        itself (no script, font or image; Content-Security-Policy
        default-src 'none'). 404 when the job kept no report (result sets
        stored before schema version 4).
      responses:
        "200":
          description: the report page
          headers:
            X-Job-Id:
              description: the job whose report is served
              schema: {type: integer}
          content:
            text/html:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}

components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer

  parameters:
    cid:
      name: cid
      in: path
      required: true
      schema: {type: integer}
    fid:
      name: fid
      in: path
      required: true
      schema: {type: integer}
    jid:
      name: jid
      in: path
      required: true
      schema: {type: integer}
    offset:
      name: offset
      in: query
      description: resume at this byte (must equal partial.received_bytes)
      schema: {type: integer, minimum: 0}
    contentRange:
      name: Content-Range
      in: header
      description: "bytes START-END/TOTAL: the piece sent (START must equal partial.received_bytes)"
      schema: {type: string}

  responses:
    Created:
      description: created
      content:
        application/json:
          schema:
            type: object
            required: [id]
            properties:
              id: {type: integer}
    UploadComplete:
      description: file complete, validated and stored
      content:
        application/json:
          schema: {$ref: "#/components/schemas/UploadResult"}
    UploadUnchanged:
      description: identical to the stored file (same SHA-256); nothing changed
      content:
        application/json:
          schema: {$ref: "#/components/schemas/UploadResult"}
    UploadPartial:
      description: piece stored; the file is not complete yet
      headers:
        Upload-Offset:
          schema: {type: integer}
      content:
        application/json:
          schema:
            type: object
            properties:
              kind: {type: string}
              state: {type: string, enum: [partial]}
              received_bytes: {type: integer}
              total_bytes: {type: integer}
    BadRequest:
      description: malformed request; `field` names the offending field
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Unauthorized:
      description: missing, unknown or revoked token
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Forbidden:
      description: the token's role may not do this
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    NotFound:
      description: no such resource in the caller's organization
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Conflict:
      description: wrong resume offset, missing inputs, or a concurrent change
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    LengthRequired:
      description: uploads need Content-Length
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    TooLarge:
      description: body over the limit; refused before it is read
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    InvalidFile:
      description: the engine's reader refused the file; nothing was kept
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}

  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message]
          properties:
            code: {type: string}
            message: {type: string}
            field: {type: string}
    Health:
      type: object
      properties:
        status: {type: string, enum: [ok, degraded]}
        db: {type: string, enum: [ok, unavailable]}
    TokenRequest:
      type: object
      additionalProperties: false
      required: [role]
      properties:
        role: {type: string, enum: [viewer, crew, admin]}
        org: {type: string, default: default}
        label: {type: string}
    TokenCreated:
      type: object
      properties:
        id: {type: integer, description: "the token's id, to revoke it by (DELETE /v1/tokens/{tid})"}
        token: {type: string}
        role: {type: string}
        org: {type: string}
    TokenInfo:
      type: object
      properties:
        id: {type: integer}
        role: {type: string, enum: [viewer, crew, admin]}
        org: {type: string}
        label: {type: string}
        created_at: {type: string, format: date-time}
        revoked_at: {type: string, format: date-time, nullable: true, description: null while valid}
    CampaignRequest:
      type: object
      additionalProperties: false
      required: [name, imu, lever_arm_m]
      properties:
        name: {type: string}
        imu:
          type: object
          additionalProperties: false
          required: [model, serial]
          properties:
            model: {type: string}
            serial: {type: string}
        lever_arm_m:
          description: IMU reference point to GNSS antenna, body FRD, m
          type: array
          minItems: 3
          maxItems: 3
          items: {type: number}
    Campaign:
      type: object
      properties:
        id: {type: integer}
        org: {type: string}
        name: {type: string}
        imu:
          type: object
          properties:
            model: {type: string}
            serial: {type: string}
        lever_arm_m:
          type: array
          items: {type: number}
        created_at: {type: string, format: date-time}
    Reference:
      type: object
      additionalProperties: false
      required: [lat_deg, lon_deg, h_m]
      description: |
        parking-position gravity; exactly one of g_mgal (absolute) and dg_mgal
        (disturbance); optionally the horizontal disturbance dgn_mgal, dge_mgal
        (north, east), as in the processing config's "reference"
      properties:
        lat_deg: {type: number}
        lon_deg: {type: number}
        h_m: {type: number}
        g_mgal: {type: number}
        dg_mgal: {type: number}
        dgn_mgal: {type: number, minimum: -2000, maximum: 2000}
        dge_mgal: {type: number, minimum: -2000, maximum: 2000}
    FlightRequest:
      type: object
      additionalProperties: false
      required: [name, date]
      properties:
        name: {type: string}
        date: {type: string, format: date}
        reference:
          description: |
            optional (default empty): the relative closure needs no reference;
            the absolute tie (tie_to_reference) and the reference closure do
          type: array
          items: {$ref: "#/components/schemas/Reference"}
        gnss: {$ref: "#/components/schemas/GnssFormat"}
    GnssFormat:
      description: |
        optional: how the flight's GNSS CSV export (GrafNav / Inertial Explorer,
        Waypoint) names its columns and separates its fields, as the processing
        config's gnss.columns and gnss.delimiter. The GNSS upload is validated
        with it, and the flight's jobs read the file with it unless their config
        gives its own. Keys of columns are gnss.csv's column names, values the
        file's header names; units stay gnss.csv's.
      type: object
      additionalProperties: false
      properties:
        columns:
          type: object
          additionalProperties: {type: string}
          example: {time_s: GPSTime, lat_deg: Latitude, lon_deg: Longitude, h_m: H-Ell}
        delimiter: {type: string, enum: [",", ";", "|", tab, space]}
    Flight:
      type: object
      properties:
        id: {type: integer}
        campaign_id: {type: integer}
        name: {type: string}
        date: {type: string, format: date}
        reference:
          type: array
          items: {$ref: "#/components/schemas/Reference"}
        gnss: {$ref: "#/components/schemas/GnssFormat"}
        uploads:
          type: object
          properties:
            imu: {$ref: "#/components/schemas/UploadStatus"}
            gnss: {$ref: "#/components/schemas/UploadStatus"}
        latest_result_job_id: {type: integer, nullable: true}
        created_at: {type: string, format: date-time}
    UploadInfo:
      type: object
      nullable: true
      properties:
        id: {type: integer}
        total_bytes: {type: integer}
        received_bytes: {type: integer}
        sha256: {type: string}
        updated_at: {type: string, format: date-time}
    UploadStatus:
      type: object
      properties:
        kind: {type: string, enum: [imu, gnss]}
        complete: {$ref: "#/components/schemas/UploadInfo"}
        partial: {$ref: "#/components/schemas/UploadInfo"}
    UploadResult:
      type: object
      properties:
        kind: {type: string}
        state: {type: string, enum: [complete]}
        unchanged: {type: boolean}
        size: {type: integer}
        sha256: {type: string}
        upload_id: {type: integer}
    CalibrationRequest:
      type: object
      additionalProperties: false
      required: [method, imu_serial, document]
      properties:
        method: {type: string, enum: [bsc, bssc, thermal, lut]}
        imu_serial: {type: string}
        document:
          type: object
          description: the calibration document (engine format, versioned)
    Calibration:
      type: object
      properties:
        id: {type: integer}
        method: {type: string}
        imu_serial: {type: string}
        document: {type: object}
        created_at: {type: string, format: date-time}
    JobRequest:
      type: object
      additionalProperties: false
      properties:
        config:
          type: object
          description: >-
            processing config (DESIGN.md, engine/processing_config.hpp), checked by the
            engine's strict parser when queued (400 naming the field, e.g. config.filter.length_s);
            lever_arm_m and reference default to the campaign's and the flight's
        calibration_id: {type: integer, nullable: true}
    Job:
      type: object
      properties:
        job_id: {type: integer}
        flight_id: {type: integer, nullable: true}
        kind: {type: string}
        state: {type: string, enum: [queued, running, succeeded, failed, cancelled]}
        progress: {type: number, minimum: 0, maximum: 1}
        stage: {type: string}
        error: {type: string, nullable: true}
        attempt: {type: integer}
        failures: {type: integer}
        max_attempts: {type: integer}
        cancel_requested: {type: boolean}
        created_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time, nullable: true}
        finished_at: {type: string, format: date-time, nullable: true}
    CampaignFlight:
      type: object
      properties:
        flight_id: {type: integer}
        flight: {type: string, description: the flight's name in the crossovers (its id as text)}
        name: {type: string}
        date: {type: string, format: date}
        job_id: {type: integer, nullable: true, description: the latest successful job used}
        skipped: {type: boolean, description: true when the flight has no successful job}
        reason: {type: string, nullable: true}
    Crossover:
      type: object
      description: one row of crossovers.csv (diff = a − b)
      properties:
        flight_a: {type: string}
        line_a: {type: string}
        flight_b: {type: string}
        line_b: {type: string}
        lat_deg: {type: number}
        lon_deg: {type: number}
        time_a_s: {type: number}
        time_b_s: {type: number}
        h_a_m: {type: number, nullable: true}
        h_b_m: {type: number, nullable: true}
        dgd_a_mgal: {type: number}
        dgd_b_mgal: {type: number}
        diff_mgal: {type: number}
        diff_adjusted_mgal: {type: number, nullable: true}
        rejected: {type: boolean}
    ClosureRow:
      type: object
      properties:
        flight_id: {type: integer}
        flight: {type: string}
        date: {type: string, format: date}
        day_of_year: {type: integer}
        sensor_temp_min_c: {type: number, nullable: true}
        sensor_temp_max_c: {type: number, nullable: true}
        closure_mgal: {type: number, nullable: true, description: without thermal correction}
        closure_thermal_mgal: {type: number, nullable: true, description: with thermal correction}
        duration_h: {type: number, nullable: true}
        drift_mgal_per_h: {type: number, nullable: true}
        drift_thermal_mgal_per_h: {type: number, nullable: true}
        job_id: {type: integer, nullable: true, description: the job without calibration}
        thermal_job_id: {type: integer, nullable: true, description: the job with a calibration}
        calibration_id: {type: integer, nullable: true, description: the calibration of thermal_job_id}
        calibration_method: {type: string, nullable: true, enum: [bsc, bssc, thermal, lut, null]}
