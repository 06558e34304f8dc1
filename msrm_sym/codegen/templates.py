"""The generated headers as templates (:class:`string.Template`), and the two backends.

The header of a role is written from these templates and the facts of each function
(:mod:`msrm_sym.codegen.c_facts`), not spliced into CasADi's header: CasADi's header is used
only to read the work sizes of its macros. The declarations are CasADi's calling convention
(the exported API of a ``CodeGenerator`` file), so the header matches the ``.c`` file.
"""

from __future__ import annotations

import dataclasses
import string

#: Every role, in file order (``catalog.ROLES``; written here so the backends need no model).
ALL_ROLES: tuple[str, ...] = ("kinematics", "dynamics", "control")


@dataclasses.dataclass(frozen=True)
class Backend:
    """How one precision is generated.

    Parameters
    ----------
    name : str
        ``"host"`` or ``"float"``: the directory under ``generated/``.
    real, integer : str
        C types of ``casadi_real`` and ``casadi_int``.
    single_precision : bool
        Run the float-literal and float-math pass (``c_passes.to_single_precision``).
    batch_size : int or None
        Items per call of the ``<symbol>_batch`` maps; None: no batch functions.
    description : str
        One line for the banners.
    symbol_suffix : str
        Appended to every linker symbol of this build (``msrm_control_step_f``), so that the
        host and the float objects link into one program. The header maps the source names
        (``msrm_control_step``) to these, so C code is the same for both builds.
    quotes_stack : bool
        The headers quote the stack figures ``make firmware-check`` recorded for the code
        (``codegen.stack_record``).
    roles : tuple of str
        The roles this backend emits (``msrm_<role>.c/.h`` each; ``catalog.ROLES`` order).
    firmware_roles : tuple of str
        Of ``roles``, those a firmware image compiles: the controller step and what it needs
        (``msrm_control.c`` stands alone). The others are emitted for host and on-target
        tests (the float plant), never linked into the image (``firmware.build``).
    """

    name: str
    real: str
    integer: str
    single_precision: bool
    batch_size: int | None
    description: str
    symbol_suffix: str = ""
    quotes_stack: bool = False
    roles: tuple[str, ...] = ALL_ROLES
    firmware_roles: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        extra = sorted(set(self.firmware_roles) - set(self.roles))
        if extra:
            raise ValueError(f"firmware_roles {extra} are not emitted (roles {self.roles})")

    def prefix(self, role: str, chart_tag: str = "") -> str:
        """CasADi's prefix of the file-level symbols of one role.

        ``msrm_control_f_``; with the chart tag ``cv_`` of the curvature-vector chart
        ``msrm_cv_control_f_``.

        Parameters
        ----------
        role : str
            The role (``"control"``).
        chart_tag : str, optional
            The chart's linker-symbol tag (``catalog.CHART_TAGS``).

        Returns
        -------
        str
            The prefix.
        """
        return f"msrm_{chart_tag}{role}{self.symbol_suffix}_"

    def linker_symbol(self, symbol: str, chart_tag: str = "") -> str:
        """The linker name of the source name ``symbol`` in this build and chart.

        ``msrm_control_step`` -> ``msrm_control_step_f`` (float), ``msrm_cv_control_step``
        (curvature-vector host), ``msrm_cv_control_step_f`` (curvature-vector float).

        Parameters
        ----------
        symbol : str
            The source name (``msrm_control_step``).
        chart_tag : str, optional
            The chart's linker-symbol tag (``catalog.CHART_TAGS``).

        Returns
        -------
        str
            The linker symbol.
        """
        return "msrm_" + chart_tag + symbol.removeprefix("msrm_") + self.symbol_suffix

    def firmware_files(self) -> tuple[str, ...]:
        """The file set a firmware image compiles.

        ``msrm_<role>.c/.h`` of every firmware role, then ``msrm_layout.h``; empty for a
        backend that is not for firmware.

        Returns
        -------
        tuple of str
            The file names.
        """
        if not self.firmware_roles:
            return ()
        files = [f"msrm_{role}{ext}" for role in self.firmware_roles for ext in (".c", ".h")]
        return (*files, "msrm_layout.h")

    @property
    def banner_text(self) -> str:
        """``description`` plus what is emitted and what firmware compiles (file banners)."""
        text = f"{self.description}. Roles emitted: {', '.join(self.roles)}"
        if self.firmware_roles:
            text += (f". Firmware compiles only {', '.join(self.firmware_files())} (roles: "
                     f"{', '.join(self.firmware_roles)}); the other roles are for host and "
                     "on-target tests")
        return text

    @property
    def casadi_options(self) -> dict:
        """Options of ``casadi.CodeGenerator`` (``prefix`` is added per role)."""
        return {"with_header": True, "casadi_real": self.real, "casadi_int": self.integer}


#: Items per call of the host batch functions (``<symbol>_batch``); the runtime splits a stack
#: of any length into chunks of this size.
BATCH_SIZE = 64

BACKENDS: dict[str, Backend] = {
    "host": Backend("host", "double", "long long int", False, BATCH_SIZE,
                    "double precision (host build: casadi_real = double, casadi_int = long long)"),
    "float": Backend("float", "float", "int", True, None,
                     "single precision (firmware build: casadi_real = float, casadi_int = int; "
                     "float literals and float math functions; linker symbols end in _f)",
                     symbol_suffix="_f", quotes_stack=True, firmware_roles=("control",)),
}

HEADER = string.Template("""\
$banner#ifndef $guard
#define $guard

#ifdef __cplusplus
extern "C" {
#endif

#if defined($other_marker)
#error "msrm $precision header after an msrm $other_name header: casadi_real is already that \
build's type, so these prototypes would be wrong. Use the host and the float build in separate \
translation units."
#endif
#ifndef casadi_real
#define casadi_real $real
#endif
#ifndef casadi_int
#define casadi_int $integer
#endif
#define $marker 1
/* casadi_real must be $real for these prototypes (compile error otherwise). */
typedef char msrm_${role}_${precision}_h_needs_casadi_real_$real\
[(sizeof(casadi_real) == sizeof($real)) ? 1 : -1];
$functions
/* Configuration this file was compiled with (CasADi version, sizes of the C types). */
void ${prefix}_casadi_version(int* major, int* minor, int* patch);
int ${prefix}_casadi_int_size(void);
int ${prefix}_casadi_real_size(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* $guard */
""")

#: The CasADi API of one generated function, as suffixes of its symbol.
API_SUFFIXES = ("", "_checkout", "_release", "_incref", "_decref", "_n_in", "_n_out",
                "_default_in", "_name_in", "_name_out", "_sparsity_in", "_sparsity_out",
                "_work", "_work_bytes")

FUNCTION = string.Template("""
${renames}${doc}int $symbol(const casadi_real** arg, casadi_real** res, casadi_int* iw, \
casadi_real* w, int mem);
int ${symbol}_checkout(void);
void ${symbol}_release(int mem);
void ${symbol}_incref(void);
void ${symbol}_decref(void);
casadi_int ${symbol}_n_in(void);
casadi_int ${symbol}_n_out(void);
casadi_real ${symbol}_default_in(casadi_int i);
const char* ${symbol}_name_in(casadi_int i);
const char* ${symbol}_name_out(casadi_int i);
const casadi_int* ${symbol}_sparsity_in(casadi_int i);
const casadi_int* ${symbol}_sparsity_out(casadi_int i);
int ${symbol}_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int ${symbol}_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, \
casadi_int *sz_w);
#define ${symbol}_SZ_ARG $sz_arg
#define ${symbol}_SZ_RES $sz_res
#define ${symbol}_SZ_IW $sz_iw
#define ${symbol}_SZ_W $sz_w
#define ${SYMBOL}_SZ_ARG ${symbol}_SZ_ARG
#define ${SYMBOL}_SZ_RES ${symbol}_SZ_RES
#define ${SYMBOL}_SZ_IW ${symbol}_SZ_IW
#define ${SYMBOL}_SZ_W ${symbol}_SZ_W
$macros""")


def function_declarations(symbol: str, doc: str, c_work: dict, macros: str = "",
                          link: str | None = None) -> str:
    """Doc block, CasADi API prototypes, work-size and port macros of one function.

    With a linker name ``link`` other than ``symbol``, each API name is first mapped to it
    (``#define msrm_control_step msrm_control_step_f``); the ``.c`` file includes this header,
    so its definitions get the same names, and C code is the same for every build and chart.

    Parameters
    ----------
    symbol : str
        The exported C symbol (source name).
    doc : str
        The doc block (``header.function_doc``, ``header.batch_doc``).
    c_work : dict
        Work sizes of the generated C: ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w``.
    macros : str, optional
        Port macros and other text placed after the declarations.
    link : str or None, optional
        The linker symbol; None: ``symbol`` itself.

    Returns
    -------
    str
        The declarations.
    """
    link = symbol if link is None else link
    renames = "".join(f"#define {symbol}{api} {link}{api}\n" for api in API_SUFFIXES)
    return FUNCTION.substitute(symbol=symbol, SYMBOL=symbol.upper(), doc=doc, macros=macros,
                               renames=renames if link != symbol else "", **c_work)


def header(backend: Backend, role: str, banner: str, functions: str,
           chart_tag: str = "") -> str:
    """The header of one role: type guards, then every function's declarations.

    Parameters
    ----------
    backend : Backend
        The precision's backend.
    role : str
        The role (``"control"``).
    banner : str
        The file's banner (``header.banner``).
    functions : str
        Every function's declarations (:func:`function_declarations`), concatenated.
    chart_tag : str, optional
        The chart's linker-symbol tag (``catalog.CHART_TAGS``).

    Returns
    -------
    str
        The header's text.
    """
    other = "float" if backend.name == "host" else "host"
    return HEADER.substitute(
        banner=banner, guard=f"MSRM_{chart_tag.upper()}{role.upper()}_{backend.name.upper()}_H",
        precision=backend.name, other_name="float" if other == "float" else "host (double)",
        marker=f"MSRM_{backend.name.upper()}_BUILD_TYPES",
        other_marker=f"MSRM_{other.upper()}_BUILD_TYPES", real=backend.real,
        integer=backend.integer, role=role, functions=functions,
        prefix=backend.prefix(role, chart_tag),
    )


WRAPPER = string.Template("""
/* Typed entry point of $symbol: one named pointer per port instead of arg[]/res[] (units,
 * NULL and in-place rules as in the block above); iw and w as stated there (NULL when
 * unused). Returns what $symbol returns (0: success). */
typedef struct ${symbol}_in {
$in_fields} ${symbol}_in;
typedef struct ${symbol}_out {
$out_fields} ${symbol}_out;
static inline int ${symbol}_call(const ${symbol}_in* in, const ${symbol}_out* out,
                                 casadi_int* iw, casadi_real* w) {
  const casadi_real* arg[${SYMBOL}_SZ_ARG];
  casadi_real* res[${SYMBOL}_SZ_RES];
$assign  return $symbol(arg, res, iw, w, 0);
}
""")


def typed_wrapper(symbol: str, inputs: list[tuple[str, int, str]],
                  outputs: list[tuple[str, int, str]]) -> str:
    """C structs of named port pointers and a ``static inline <symbol>_call``.

    The field names are the lower-case port names, the indices the ``<SYMBOL>_IN_<NAME>``
    (``_OUT_``) macros.

    Parameters
    ----------
    symbol : str
        The exported C symbol.
    inputs : list of tuple of (str, int, str)
        (port name, number of elements, unit) of each input, in port order.
    outputs : list of tuple of (str, int, str)
        The same of each output.

    Returns
    -------
    str
        The C of ``<symbol>_in``, ``<symbol>_out`` and ``<symbol>_call``.
    """
    up = symbol.upper()

    def fields(ports, const):
        return "".join(f"  {const}casadi_real* {name.lower()}; /* {n} element(s) [{doc}] */\n"
                       for name, n, doc in ports)

    assign = "".join(f"  arg[{up}_IN_{name.upper()}] = in->{name.lower()};\n"
                     for name, _, _ in inputs)
    assign += "".join(f"  res[{up}_OUT_{name.upper()}] = out->{name.lower()};\n"
                      for name, _, _ in outputs)
    return WRAPPER.substitute(symbol=symbol, SYMBOL=up, in_fields=fields(inputs, "const "),
                              out_fields=fields(outputs, ""), assign=assign)
