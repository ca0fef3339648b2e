# Doxygen input filter for ribbonlap's public headers (cmake/Doxyfile.in: INPUT_FILTER).
#
# The headers document every declaration in plain C comments, as the project's style asks; Doxygen reads
# only its own comment forms. This filter makes the translation on the fly, so the sources stay as they are
# and a comment there is the API reference's text:
#  - the first comment of a file, before any code, documents the file (@file);
#  - a comment on lines of its own documents the declaration that follows it;
#  - a comment after code on the same line documents that code (a struct member, an enumerator);
#  - section separators ("/* ---- the check ---- */") stay plain comments;
#  - a declaration of several members in one statement ("double theta, mu, phi; /* rad */") becomes one
#    declaration per member in a member group, so that each gets the comment (DISTRIBUTE_GROUP_DOC);
#  - inside comments "<" and ">" are escaped, so that "<file>:<row>" is not read as an HTML tag.
# The output keeps the input's line numbers, so Doxygen's warnings point at the real lines.

function escape_doc(text) {
    gsub(/</, "\\<", text)
    gsub(/>/, "\\>", text)
    return text
}

# "    double *s, *n, dn[3];" -> "    /**@{*/ double *s; double *n; double dn[3];"; other code unchanged.
# Sets group_open when it made a group, which the caller closes after the member's comment.
function split_members(code,    body, pieces, n, i, type, first, out) {
    group_open = 0
    if (code !~ /,/ || code !~ /;[ \t]*$/ || code ~ /[(){}=#"]/) return code
    body = code
    sub(/;[ \t]*$/, "", body)
    n = split(body, pieces, ",")
    if (!match(pieces[1], /\**[A-Za-z_][A-Za-z0-9_]*(\[[^]]*\])*[ \t]*$/)) return code
    type = substr(pieces[1], 1, RSTART - 1)
    first = substr(pieces[1], RSTART)
    if (type !~ /[A-Za-z_]/) return code
    match(type, /^[ \t]*/)
    out = substr(type, 1, RLENGTH) "/**@{*/"
    type = substr(type, RLENGTH + 1)
    sub(/[ \t]+$/, "", type)
    for (i = 1; i <= n; ++i) {
        if (i > 1) first = pieces[i]
        gsub(/^[ \t]+|[ \t]+$/, "", first)
        out = out " " type " " first ";"
    }
    out = out " "
    group_open = 1
    return out
}

BEGIN { in_comment = 0; file_comment = 0; first_comment = 1; code_seen = 0; close_group = 0 }

{
    line = $0
    out = ""
    while (length(line) > 0) {
        if (in_comment) {
            end = index(line, "*/")
            if (end == 0) {
                out = out (doc_comment ? escape_doc(line) : line)
                line = ""
            } else {
                out = out (doc_comment ? escape_doc(substr(line, 1, end - 1)) : substr(line, 1, end - 1))
                out = out (file_comment ? " @file" : "") "*/"
                if (close_group) out = out " /**@}*/"
                line = substr(line, end + 2)
                in_comment = 0; file_comment = 0; close_group = 0
            }
            continue
        }
        start = index(line, "/*")
        code = start ? substr(line, 1, start - 1) : line
        if (code ~ /[^ \t]/) {
            code_seen = 1
            code = split_members(code)
        } else {
            group_open = 0
        }
        out = out code
        if (!start) {
            if (group_open) out = out " /**@}*/"
            line = ""
            continue
        }
        rest = substr(line, start + 2)
        in_comment = 1
        doc_comment = 1
        if (substr(rest, 1, 1) == "*" || rest ~ /^[ \t]*-[-]/) {
            out = out "/*"      # already a Doxygen comment, or a section separator
            doc_comment = 0
        } else if (first_comment && !code_seen) {
            out = out "/**"
            file_comment = 1
        } else if (code ~ /[^ \t]/) {
            out = out "/**<"
        } else {
            out = out "/**"
        }
        close_group = group_open
        first_comment = 0
        line = rest
    }
    print out
}
